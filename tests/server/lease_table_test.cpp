#include "lease_table.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "json/spec_json.hpp"
#include "server_test_support.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using testing::fake_samples;
using testing::FakeClock;
using testing::TempDatabase;

TEST(LeaseTable, TakesTheExpiredLeasesEarliestFirstAndKeepsTheOthers) {
  LeaseTable table;
  table.grant("b", HeldLease{1, "w", 20.0, 100, 0, 0.0, nullptr});
  table.grant("a", HeldLease{2, "w", 10.0, 100, 0, 0.0, nullptr});
  table.grant("c", HeldLease{1, "w", 40.0, 100, 0, 0.0, nullptr});
  const auto expired = table.take_expired(20.0);
  ASSERT_EQ(expired.size(), 2u);
  EXPECT_EQ(expired[0].first, "a");
  EXPECT_EQ(expired[1].first, "b");
  EXPECT_EQ(table.size(), 1u);
  EXPECT_TRUE(table.find("c"));
  EXPECT_FALSE(table.find("a"));
}

class HeldLeaseTest : public ::testing::Test {
 protected:
  void SetUp() override { open(); }
  void open() {
    store.reset();
    store = std::make_unique<Store>(file.path(), StoreOptions{30.0, 3}, clock.function());
  }
  std::int64_t event_count() { return store->counters().events; }

  TempDatabase file;
  FakeClock clock;
  std::unique_ptr<Store> store;
};

TEST_F(HeldLeaseTest, AHeartbeatExtendsTheLeaseWithoutAnEvent) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  const auto events = event_count();
  clock.now += 20.0;
  EXPECT_DOUBLE_EQ(store->heartbeat(lease->job_id, lease->attempt, 40, 0.4), clock.now + 30.0);
  EXPECT_EQ(event_count(), events);
  const JobRecord job = store->job(lease->job_id);
  ASSERT_TRUE(job.lease_expires_at);
  EXPECT_DOUBLE_EQ(*job.lease_expires_at, clock.now + 30.0);
  EXPECT_EQ(job.progress_step, 40u);
  // The extension is what the sweeper and the writes go by.
  clock.now += 29.0;
  EXPECT_EQ(store->expire_leases(), 0);
  EXPECT_EQ(store->store_samples(lease->job_id, lease->attempt, fake_samples(0, 1)).stored, 1);
  clock.now += 1.0;
  EXPECT_EQ(store->expire_leases(), 1);
}

TEST_F(HeldLeaseTest, ARestartGrantsEveryRunningJobAFreshLeaseAndLeasesNoJobTwice) {
  store->submit_sweep(testing::small_sweep());  // 4 jobs
  const auto first = store->lease("w1");
  const auto second = store->lease("w2");
  clock.now += 25.0;
  store->heartbeat(first->job_id, first->attempt, 25, 0.25);  // told: until now + 30
  const double told_first = clock.now + 30.0;
  const double told_second = second->lease_expires_at;

  // The server dies 4 s later (its heartbeat extension was never written) and comes
  // back 20 s after that.
  clock.now += 4.0;
  const auto events = event_count();
  store.reset();
  clock.now += 20.0;
  open();
  EXPECT_EQ(store->jobs_by_state().at("running"), 2);
  // Neither lease ends before what its worker was told: both run 30 s from the restart.
  EXPECT_DOUBLE_EQ(*store->job(first->job_id).lease_expires_at, clock.now + 30.0);
  EXPECT_DOUBLE_EQ(*store->job(second->job_id).lease_expires_at, clock.now + 30.0);
  EXPECT_GT(clock.now + 30.0, told_first);
  EXPECT_GT(clock.now + 30.0, told_second);
  EXPECT_EQ(store->expire_leases(), 0);
  // The two other jobs are leased, never the held ones.
  const auto third = store->lease("w3");
  const auto fourth = store->lease("w4");
  ASSERT_TRUE(third && fourth);
  for (const auto* other : {&*third, &*fourth}) {
    EXPECT_NE(other->job_id, first->job_id);
    EXPECT_NE(other->job_id, second->job_id);
  }
  EXPECT_FALSE(store->lease("w5"));
  // The holders carry on under their attempts.
  clock.now += 10.0;
  EXPECT_DOUBLE_EQ(store->heartbeat(first->job_id, first->attempt, 50, 0.5), clock.now + 30.0);
  EXPECT_EQ(store->store_samples(second->job_id, second->attempt, fake_samples(0, 1)).stored, 1);
  EXPECT_EQ(event_count(), events + 3);  // two leases and one upload

  // A holder that never heartbeats again loses its lease a full period after the restart.
  clock.now += 20.0;
  EXPECT_EQ(store->expire_leases(), 3);  // second, third and fourth; first was extended
  const auto again = store->lease("w6");
  ASSERT_TRUE(again);
  EXPECT_NE(again->job_id, first->job_id);
  EXPECT_EQ(again->attempt, 2);
}

TEST_F(HeldLeaseTest, AnEndedLeaseRefusesHeartbeatsNamingTheReason) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  store->release(lease->job_id, lease->attempt);
  try {
    store->heartbeat(lease->job_id, lease->attempt, 1, 0.01);
    FAIL() << "a heartbeat of a released lease was accepted";
  } catch (const ConflictError& error) {
    EXPECT_EQ(error.code(), "not_running");
    EXPECT_NE(std::string(error.what()).find("queued"), std::string::npos) << error.what();
  }
  const auto next = store->lease("v");
  try {
    store->heartbeat(next->job_id, 1, 1, 0.01);
    FAIL() << "a heartbeat of the stale attempt 1 was accepted";
  } catch (const ConflictError& error) {
    EXPECT_EQ(error.code(), "stale_attempt");
  }
  EXPECT_THROW(store->heartbeat("0000000000000000", 1, 1, 0.01), NotFoundError);
  try {
    store->heartbeat(next->job_id, next->attempt, 1000000, 0.01);
    FAIL() << "a heartbeat beyond the job's steps was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'step'"), std::string::npos) << error.what();
  }
}

TEST_F(HeldLeaseTest, AnUploadRefusedAfterTheLeaseEndedKeepsTheLeaseEnded) {
  // An expiry committed with nothing else: the job's later lease is its own.
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  clock.now += 31.0;
  EXPECT_THROW(store->store_samples(lease->job_id, lease->attempt, fake_samples(0, 1)),
               ConflictError);
  EXPECT_EQ(store->expire_leases(), 1);
  EXPECT_THROW(store->heartbeat(lease->job_id, lease->attempt, 1, 0.01), ConflictError);
  EXPECT_EQ(store->job(lease->job_id).state, JobState::Queued);
}

}  // namespace
}  // namespace shearflow
