#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "server_test_support.hpp"
#include "sqlite_db.hpp"
#include "store.hpp"

namespace shearflow {
namespace {

using testing::FakeClock;
using testing::TempDatabase;

// tests/server/data/heartbeats_v6.db: written by main's server before heartbeats were
// held in memory, SIGKILLed with two jobs running (scripts/make-heartbeat-fixture.sh):
// three `heartbeat` events; job 1 (attempt 1, step 50) and job 2 (attempt 2, step 75)
// running with 600 s leases, two jobs queued.
class HeldLeaseMigration : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::copy_file(SHEARFLOW_SOURCE_DIR "/tests/server/data/heartbeats_v6.db",
                               file.path());
    SqliteDatabase db(file.path());
    heartbeat_events = db.query_int("SELECT COUNT(*) FROM events WHERE type = 'heartbeat'");
    events = db.query_int("SELECT COUNT(*) FROM events");
    // Long after every lease the old server granted had run out.
    clock.now = 1000.0 + static_cast<double>(db.query_int(
                             "SELECT CAST(MAX(lease_expires_at) AS INTEGER) FROM jobs"));
  }
  std::vector<JobRecord> running(Store& store) {
    JobFilter filter;
    filter.state = JobState::Running;
    return store.jobs(filter);
  }

  TempDatabase file;
  FakeClock clock;
  std::int64_t heartbeat_events = 0;
  std::int64_t events = 0;
};

TEST_F(HeldLeaseMigration, RebuildsIdenticalProjectionsFromTheOldHeartbeatEvents) {
  ASSERT_EQ(heartbeat_events, 3);
  Store store(file.path(), StoreOptions{30.0, 3}, clock.function());
  const std::string opened = store.projection_dump();
  EXPECT_EQ(store.rebuild_projections(), events);
  EXPECT_EQ(store.projection_dump(), opened);
  // The old heartbeats' progress is in the projection, as before.
  const auto jobs = running(store);
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].progress_step, 50u);
  EXPECT_EQ(jobs[1].progress_step, 75u);
}

TEST_F(HeldLeaseMigration, TheRunningJobsGetFreshLeasesAndAreNotLeasedAgain) {
  Store store(file.path(), StoreOptions{30.0, 3}, clock.function());
  const auto held = running(store);
  ASSERT_EQ(held.size(), 2u);
  for (const JobRecord& job : held) {
    ASSERT_TRUE(job.lease_expires_at) << job.id;
    EXPECT_DOUBLE_EQ(*job.lease_expires_at, clock.now + 30.0) << job.id;
  }
  EXPECT_EQ(store.expire_leases(), 0);
  // Only the two queued jobs are leased.
  for (const char* worker : {"new-a", "new-b"}) {
    const auto lease = store.lease(worker);
    ASSERT_TRUE(lease);
    EXPECT_NE(lease->job_id, held[0].id);
    EXPECT_NE(lease->job_id, held[1].id);
  }
  EXPECT_FALSE(store.lease("new-c"));
  // The holders carry on under their attempts; the heartbeat writes no event.
  const auto before = store.counters().events;
  clock.now += 20.0;
  EXPECT_DOUBLE_EQ(store.heartbeat(held[1].id, held[1].attempt, 80, 0.8), clock.now + 30.0);
  EXPECT_EQ(store.counters().events, before);
  // The one that stays silent loses its lease a full period after the opening.
  clock.now += 10.0;
  EXPECT_EQ(store.expire_leases(), 3);  // job 1 and the two leased at the opening
  EXPECT_EQ(store.job(held[0].id).state, JobState::Queued);
  EXPECT_EQ(store.job(held[1].id).state, JobState::Running);
}

}  // namespace
}  // namespace shearflow
