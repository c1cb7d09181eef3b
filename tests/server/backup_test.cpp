#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>

#include "server_test_support.hpp"
#include "sqlite_db.hpp"
#include "store.hpp"

namespace shearflow {
namespace {

using nlohmann::json;
using testing::fake_samples;
using testing::FakeClock;
using testing::TempDatabase;

// Keeps leasing, uploading sample by sample and completing jobs until told to stop.
void upload_until_stopped(Store& store, const std::atomic<bool>& stop, std::atomic<int>& writes) {
  while (!stop) {
    const auto lease = store.lease("writer");
    if (!lease) return;
    for (std::uint64_t index = 0; index < 4 && !stop; ++index) {
      store.store_samples(lease->job_id, lease->attempt, fake_samples(index, index + 1));
      ++writes;
    }
    if (!stop) store.complete(lease->job_id, lease->attempt);
  }
}

TEST(Backup, CopiesALiveDatabaseWithEverythingCommittedBeforeItAndRebuildsIdentically) {
  TempDatabase live;
  TempDatabase copy;  // a path that does not exist yet
  FakeClock clock;
  Store store(live.path(), {}, clock.function());
  json sweep = testing::small_sweep();
  sweep["seeds"] = 200;  // 400 jobs, 1600 samples: the writer outlasts the backup
  store.submit_sweep(sweep);
  std::atomic<bool> stop{false};
  std::atomic<int> writes{0};
  std::thread writer([&] { upload_until_stopped(store, stop, writes); });
  while (writes < 100) std::this_thread::yield();

  // Everything stored before the backup starts; the writer goes on during it.
  std::map<std::string, std::vector<std::string>> acknowledged;
  JobFilter all;
  all.limit = 100000;
  for (const JobRecord& job : store.jobs(all)) {
    acknowledged[job.id] = store.job_samples(job.id, 0, job.samples_expected);
  }
  const int writes_before = writes;
  const BackupReport report = backup_database(live.path(), copy.path(), {1, 0.0});
  const int writes_after = writes;
  stop = true;
  writer.join();

  EXPECT_GT(report.steps, 10);  // one page a step: many steps, the writer between them
  EXPECT_GT(writes_after, writes_before) << "the writer was blocked for the whole backup";
  EXPECT_EQ(std::filesystem::file_size(copy.path()), static_cast<std::uintmax_t>(report.bytes));
  EXPECT_FALSE(std::filesystem::exists(copy.path() + ".partial"));

  Store restored(copy.path(), {}, clock.function());
  std::size_t samples = 0;
  for (const auto& [job_id, stored] : acknowledged) {
    const auto copied = restored.job_samples(job_id, 0, stored.size());
    EXPECT_EQ(copied, stored) << "job " << job_id;
    samples += stored.size();
  }
  EXPECT_GE(samples, 100u);
  const std::string projections = restored.projection_dump();
  restored.rebuild_projections();
  EXPECT_EQ(restored.projection_dump(), projections);
}

TEST(Backup, RefusesToOverwriteAnExistingFileOrToCopyAMissingDatabase) {
  TempDatabase live;
  TempDatabase copy;  // a path that does not exist yet
  { Store store(live.path()); }
  backup_database(live.path(), copy.path());
  try {
    backup_database(live.path(), copy.path());
    FAIL() << "an existing copy was overwritten";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("exists already"), std::string::npos) << error.what();
  }
  EXPECT_THROW(backup_database(live.path() + ".missing", copy.path() + "2"), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(live.path() + ".missing"));
  EXPECT_THROW(backup_database(live.path(), live.path()), std::invalid_argument);
}

}  // namespace
}  // namespace shearflow
