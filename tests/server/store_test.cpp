#include "store.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "json/spec_json.hpp"
#include "server_test_support.hpp"
#include "simulation.hpp"
#include "sqlite_db.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;
using testing::fake_samples;
using testing::FakeClock;
using testing::TempDatabase;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override { open(); }
  void open(int max_attempts = 3) {
    store.reset();
    store =
        std::make_unique<Store>(file.path(), StoreOptions{30.0, max_attempts}, clock.function());
  }
  std::int64_t event_count() { return store->counters().events; }

  TempDatabase file;
  FakeClock clock;
  std::unique_ptr<Store> store;
};

TEST_F(StoreTest, ResubmittingASweepCreatesNothing) {
  const SubmitResult first = store->submit_sweep(testing::small_sweep());
  EXPECT_TRUE(first.sweep_created);
  EXPECT_EQ(first.created, 4);
  EXPECT_EQ(first.existing, 0);
  const auto events = event_count();

  const SubmitResult again = store->submit_sweep(testing::small_sweep());
  EXPECT_FALSE(again.sweep_created);
  EXPECT_EQ(again.sweep_id, first.sweep_id);
  EXPECT_EQ(again.created, 0);
  EXPECT_EQ(again.existing, 4);
  EXPECT_EQ(again.job_ids, first.job_ids);
  EXPECT_EQ(event_count(), events);
  EXPECT_EQ(store->jobs_by_state().at("queued"), 4);
}

TEST_F(StoreTest, AnOverlappingSweepSharesTheExistingJobs) {
  store->submit_sweep(testing::small_sweep());
  json wider = testing::small_sweep("wider");
  wider["grid"]["u"] = {0.1, 0.2, 0.3};
  const SubmitResult result = store->submit_sweep(wider);
  EXPECT_TRUE(result.sweep_created);
  EXPECT_EQ(result.created, 2);
  EXPECT_EQ(result.existing, 4);
  EXPECT_EQ(store->sweep(result.sweep_id).jobs_total, 6);
  EXPECT_EQ(store->job(result.job_ids[0]).sweep_ids.size(), 2u);
}

TEST_F(StoreTest, AnInvalidSweepWritesNothing) {
  json bad = testing::small_sweep();
  bad["grid"]["u"] = {0.1, 99.0};
  EXPECT_THROW(store->submit_sweep(bad), std::invalid_argument);
  EXPECT_EQ(event_count(), 0);
  EXPECT_TRUE(store->sweeps().empty());
}

TEST_F(StoreTest, LeasesJobsInSubmissionOrderWithAttemptOne) {
  const SubmitResult sweep = store->submit_sweep(testing::small_sweep());
  for (const std::string& expected : sweep.job_ids) {
    const auto lease = store->lease("worker-a:1");
    ASSERT_TRUE(lease);
    EXPECT_EQ(lease->job_id, expected);
    EXPECT_EQ(lease->attempt, 1);
    EXPECT_DOUBLE_EQ(lease->lease_expires_at, clock.now + 30.0);
    EXPECT_FALSE(lease->checkpoint);
    EXPECT_EQ(spec_from_json(lease->spec).seed, store->job(expected).seed);
  }
  EXPECT_FALSE(store->lease("worker-a:1"));
  EXPECT_EQ(store->jobs_by_state().at("running"), 4);
}

TEST_F(StoreTest, HeartbeatExtendsTheLeaseAndRecordsProgress) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  clock.now += 20.0;
  const double expires = store->heartbeat(lease->job_id, lease->attempt, 40, 0.4);
  EXPECT_DOUBLE_EQ(expires, clock.now + 30.0);
  clock.now += 20.0;  // past the first expiry, within the extended one
  EXPECT_EQ(store->expire_leases(), 0);
  const JobRecord job = store->job(lease->job_id);
  EXPECT_EQ(job.progress_step, 40u);
  EXPECT_DOUBLE_EQ(job.progress_time, 0.4);
}

TEST_F(StoreTest, AnExpiredLeaseGoesBackToTheQueueAndTheStaleAttemptIsRefused) {
  store->submit_sweep(testing::small_sweep());
  const auto first = store->lease("w1");
  clock.now += 31.0;
  // Before the sweeper runs, the expired lease already refuses writes.
  EXPECT_THROW(store->heartbeat(first->job_id, first->attempt, 10, 0.1), ConflictError);
  EXPECT_EQ(store->expire_leases(), 1);
  EXPECT_EQ(store->job(first->job_id).state, JobState::Queued);

  const auto second = store->lease("w2");
  ASSERT_TRUE(second);
  EXPECT_EQ(second->job_id, first->job_id);
  EXPECT_EQ(second->attempt, 2);

  const auto events = event_count();
  try {
    store->store_samples(first->job_id, first->attempt, fake_samples(0, 1));
    FAIL() << "a write with the stale attempt 1 was accepted";
  } catch (const ConflictError& error) {
    EXPECT_EQ(error.code(), "stale_attempt");
  }
  EXPECT_THROW(store->complete(first->job_id, first->attempt), ConflictError);
  EXPECT_THROW(store->release(first->job_id, first->attempt), ConflictError);
  EXPECT_THROW(store->fail(first->job_id, first->attempt, "late"), ConflictError);
  EXPECT_EQ(event_count(), events);
  EXPECT_EQ(store->job(first->job_id).samples_stored, 0u);
  EXPECT_EQ(store->job(first->job_id).state, JobState::Running);

  bool saw_expiry = false;
  for (const Event& event : store->job_events(first->job_id)) {
    saw_expiry = saw_expiry || event.type() == EventType::LeaseExpired;
  }
  EXPECT_TRUE(saw_expiry);
}

TEST_F(StoreTest, AJobIsFailedAfterMaxAttempts) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  const std::string job_id = lease->job_id;
  store->fail(job_id, 1, "out of memory");
  EXPECT_EQ(store->job(job_id).state, JobState::Queued);
  EXPECT_EQ(store->lease("w")->job_id, job_id);  // requeued first: it was submitted first
  clock.now += 31.0;
  store->expire_leases();
  EXPECT_EQ(store->lease("w")->attempt, 3);
  store->fail(job_id, 3, "segfault");
  const JobRecord job = store->job(job_id);
  EXPECT_EQ(job.state, JobState::Failed);
  EXPECT_EQ(job.failed_attempts, 3);
  ASSERT_TRUE(job.last_error);
  EXPECT_NE(job.last_error->find("3 failed attempts"), std::string::npos) << *job.last_error;
  EXPECT_NE(job.last_error->find("segfault"), std::string::npos) << *job.last_error;
}

TEST_F(StoreTest, ReleaseRequeuesWithoutCountingAFailure) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  store->release(lease->job_id, lease->attempt);
  const JobRecord job = store->job(lease->job_id);
  EXPECT_EQ(job.state, JobState::Queued);
  EXPECT_EQ(job.failed_attempts, 0);
  EXPECT_EQ(store->lease("w")->attempt, 2);
}

TEST_F(StoreTest, SampleUploadsAreIdempotentByIndex) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  const SampleUploadResult first = store->store_samples(lease->job_id, 1, fake_samples(0, 2));
  EXPECT_EQ(first.stored, 2);
  EXPECT_EQ(first.duplicates, 0);
  const auto events = event_count();

  const SampleUploadResult repeat = store->store_samples(lease->job_id, 1, fake_samples(0, 2));
  EXPECT_EQ(repeat.stored, 0);
  EXPECT_EQ(repeat.duplicates, 2);
  EXPECT_EQ(event_count(), events);

  const SampleUploadResult overlap = store->store_samples(lease->job_id, 1, fake_samples(1, 3));
  EXPECT_EQ(overlap.stored, 1);
  EXPECT_EQ(overlap.duplicates, 1);

  const auto stored = store->job_samples(lease->job_id, 0, 100);
  ASSERT_EQ(stored.size(), 3u);
  for (std::size_t i = 0; i < stored.size(); ++i) {
    EXPECT_EQ(json::parse(stored[i]).at("index"), i);
  }
  EXPECT_EQ(store->job(lease->job_id).samples_stored, 3u);
}

TEST_F(StoreTest, SamplesWithAGapOrBeyondTheEndAreRefusedWhole) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  json gap = fake_samples(0, 1);
  gap.push_back(testing::fake_sample(2));
  try {
    store->store_samples(lease->job_id, 1, gap);
    FAIL() << "a gap was accepted";
  } catch (const UnprocessableError& error) {
    EXPECT_EQ(error.code(), "sample_gap");
    EXPECT_NE(std::string(error.what()).find("samples[1].index = 2"), std::string::npos)
        << error.what();
  }
  EXPECT_EQ(store->job(lease->job_id).samples_stored, 0u);  // not even sample 0
  EXPECT_THROW(store->store_samples(lease->job_id, 1, fake_samples(0, 5)), UnprocessableError);
  EXPECT_THROW(store->store_samples(lease->job_id, 1, json::array({json{{"index", 0}}})),
               std::invalid_argument);
}

TEST_F(StoreTest, CompletionNeedsEverySample) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  store->store_samples(lease->job_id, 1, fake_samples(0, 3));
  try {
    store->complete(lease->job_id, 1);
    FAIL() << "completed with 3 of 4 samples";
  } catch (const ConflictError& error) {
    EXPECT_EQ(error.code(), "samples_missing");
  }
  store->store_samples(lease->job_id, 1, fake_samples(3, 4));
  store->complete(lease->job_id, 1);
  const JobRecord job = store->job(lease->job_id);
  EXPECT_EQ(job.state, JobState::Completed);
  EXPECT_DOUBLE_EQ(job.progress_time, job.t_end);
  EXPECT_THROW(store->complete(lease->job_id, 1), ConflictError);
}

TEST_F(StoreTest, CancelStopsAJobAndFencesItsWorker) {
  const SubmitResult sweep = store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  store->cancel_job(lease->job_id, "wrong parameters");
  EXPECT_EQ(store->job(lease->job_id).state, JobState::Cancelled);
  EXPECT_THROW(store->heartbeat(lease->job_id, lease->attempt, 1, 0.01), ConflictError);
  EXPECT_THROW(store->cancel_job(lease->job_id, ""), ConflictError);
  EXPECT_EQ(store->cancel_sweep(sweep.sweep_id, ""), 3);
  EXPECT_FALSE(store->lease("w"));
  EXPECT_THROW(store->cancel_job("0000000000000000", ""), NotFoundError);
}

// A checkpoint taken from a real simulation of the job's spec.
std::vector<std::uint8_t> real_checkpoint(const json& spec_json, std::uint64_t steps) {
  Simulation simulation(spec_from_json(spec_json));
  simulation.advance(steps, [](const Sample&) {});
  return simulation.checkpoint();
}

// Leases the job again and lets that lease expire after `work` ran under it.
template <typename Work>
std::int64_t attempt_then_expire(Store& store, FakeClock& clock, const std::string& job_id,
                                 Work work) {
  const auto lease = store.lease("w");
  EXPECT_TRUE(lease && lease->job_id == job_id);
  work(lease->attempt);
  clock.now += 31.0;
  EXPECT_EQ(store.expire_leases(), 1);
  return lease->attempt;
}

TEST_F(StoreTest, ExpiredAttemptsThatStoredSomethingNewNeverFailTheJob) {
  store->submit_sweep(testing::small_sweep());  // max attempts 3
  const std::string job_id = store->lease("w")->job_id;
  clock.now += 31.0;
  store->expire_leases();                              // attempt 1: nothing stored, counts
  for (std::uint64_t index = 0; index < 3; ++index) {  // attempts 2-4: one new sample each
    attempt_then_expire(*store, clock, job_id, [&](std::int64_t attempt) {
      store->store_samples(job_id, attempt, fake_samples(0, index + 1));  // old ones again too
    });
  }
  const JobRecord after_samples = store->job(job_id);
  EXPECT_EQ(after_samples.state, JobState::Queued);
  EXPECT_EQ(after_samples.failed_attempts, 1);
  const auto checkpoint = real_checkpoint(after_samples.spec, 75);        // after the 3 samples
  attempt_then_expire(*store, clock, job_id, [&](std::int64_t attempt) {  // 5: a checkpoint
    store->store_samples(job_id, attempt, fake_samples(0, 3));
    EXPECT_TRUE(store->store_checkpoint(job_id, attempt, checkpoint).stored);
  });
  EXPECT_EQ(store->job(job_id).failed_attempts, 1);

  const auto last = store->lease("w");
  EXPECT_EQ(last->attempt, 6);
  ASSERT_TRUE(last->checkpoint);
  EXPECT_EQ(last->checkpoint->step, 75u);
  store->store_samples(job_id, last->attempt, fake_samples(3, 4));
  store->complete(job_id, last->attempt);
  EXPECT_EQ(store->job(job_id).state, JobState::Completed);

  const std::string live = store->projection_dump();
  store->rebuild_projections();
  EXPECT_EQ(store->projection_dump(), live);
}

TEST_F(StoreTest, ExpiredAttemptsWithoutProgressFailTheJobAtMaxAttempts) {
  store->submit_sweep(testing::small_sweep());  // max attempts 3
  const std::string job_id = store->lease("w")->job_id;
  const auto checkpoint = real_checkpoint(store->job(job_id).spec, 50);
  // Attempt 1 gets as far as sample 1 and a checkpoint, then dies: progress, no count.
  store->store_samples(job_id, 1, fake_samples(0, 2));
  store->store_checkpoint(job_id, 1, checkpoint);
  clock.now += 31.0;
  store->expire_leases();
  EXPECT_EQ(store->job(job_id).failed_attempts, 0);
  // A poison job: every later attempt dies at the same step, sending only what is stored.
  auto same_again = [&](std::int64_t attempt) {
    EXPECT_EQ(store->store_samples(job_id, attempt, fake_samples(0, 2)).duplicates, 2);
    EXPECT_FALSE(store->store_checkpoint(job_id, attempt, checkpoint).stored);
    store->heartbeat(job_id, attempt, 60, 0.6);
  };
  attempt_then_expire(*store, clock, job_id, same_again);
  attempt_then_expire(*store, clock, job_id, same_again);
  EXPECT_EQ(store->job(job_id).state, JobState::Queued);
  EXPECT_EQ(store->job(job_id).failed_attempts, 2);
  attempt_then_expire(*store, clock, job_id, same_again);
  const JobRecord job = store->job(job_id);
  EXPECT_EQ(job.state, JobState::Failed);
  EXPECT_EQ(job.failed_attempts, 3);
  ASSERT_TRUE(job.last_error);
  EXPECT_NE(job.last_error->find("3 failed attempts without progress"), std::string::npos)
      << *job.last_error;

  const std::string live = store->projection_dump();
  store->rebuild_projections();
  EXPECT_EQ(store->projection_dump(), live);
}

TEST_F(StoreTest, AReportedFailureCountsEvenAfterProgress) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  store->store_samples(lease->job_id, 1, fake_samples(0, 1));
  store->fail(lease->job_id, 1, "diverged");
  EXPECT_EQ(store->job(lease->job_id).failed_attempts, 1);
}

TEST_F(StoreTest, RetryPutsFailedAndCancelledJobsBackToResumeFromTheirCheckpoint) {
  const SubmitResult sweep = store->submit_sweep(testing::small_sweep());
  open(1);  // one failure fails a job
  const auto first = store->lease("w");
  const std::string failed_id = first->job_id;
  store->store_samples(failed_id, 1, fake_samples(0, 2));
  store->store_checkpoint(failed_id, 1, real_checkpoint(first->spec, 50));
  store->fail(failed_id, 1, "segfault");
  ASSERT_EQ(store->job(failed_id).state, JobState::Failed);
  const std::string cancelled_id = sweep.job_ids[1];
  store->cancel_job(cancelled_id, "by mistake");

  const SubmitResult again = store->submit_sweep(testing::small_sweep());
  EXPECT_EQ(again.failed, 1);
  EXPECT_EQ(again.cancelled, 1);

  const RetryResult result = store->retry_jobs({sweep.sweep_id, {}});
  EXPECT_EQ(result.retried, (std::vector<std::string>{failed_id, cancelled_id}));
  ASSERT_EQ(result.skipped.size(), 2u);  // the other two are queued
  EXPECT_EQ(result.skipped[0].state, JobState::Queued);
  const JobRecord job = store->job(failed_id);
  EXPECT_EQ(job.state, JobState::Queued);
  EXPECT_EQ(job.failed_attempts, 0);
  EXPECT_FALSE(job.finished_at);
  EXPECT_EQ(store->job_events(failed_id).back().type(), EventType::JobRetried);

  const auto resumed = store->lease("w");
  EXPECT_EQ(resumed->job_id, failed_id);
  EXPECT_EQ(resumed->attempt, 2);
  EXPECT_EQ(resumed->samples_stored, 2u);
  ASSERT_TRUE(resumed->checkpoint);
  EXPECT_EQ(resumed->checkpoint->step, 50u);
  EXPECT_EQ(store->lease("w")->job_id, cancelled_id);

  const std::string live = store->projection_dump();
  store->rebuild_projections();
  EXPECT_EQ(store->projection_dump(), live);
}

TEST_F(StoreTest, RetryOfAnUnknownJobIsNotFoundNamingItAndWritesNothing) {
  const SubmitResult sweep = store->submit_sweep(testing::small_sweep());
  store->cancel_job(sweep.job_ids[0], "");
  const auto events = event_count();
  try {
    store->retry_jobs({std::nullopt, {sweep.job_ids[0], "no-such-job"}});
    FAIL() << "an unknown job id was accepted";
  } catch (const NotFoundError& error) {
    EXPECT_NE(std::string(error.what()).find("'no-such-job'"), std::string::npos) << error.what();
  }
  EXPECT_THROW(store->retry_jobs({std::string("no-such-sweep"), {}}), NotFoundError);
  EXPECT_THROW(store->retry_jobs({}), std::invalid_argument);
  EXPECT_EQ(event_count(), events);
  EXPECT_EQ(store->job(sweep.job_ids[0]).state, JobState::Cancelled);
}

TEST_F(StoreTest, StoresAValidCheckpointOnceAndOnlyAfterItsSamples) {
  store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  const auto bytes = real_checkpoint(lease->spec, 50);  // after 2 samples

  try {
    store->store_checkpoint(lease->job_id, 1, bytes);
    FAIL() << "a checkpoint preceding unstored samples was accepted";
  } catch (const ConflictError& error) {
    EXPECT_EQ(error.code(), "samples_missing");
  }
  store->store_samples(lease->job_id, 1, fake_samples(0, 2));
  EXPECT_TRUE(store->store_checkpoint(lease->job_id, 1, bytes).stored);
  const auto events = event_count();
  EXPECT_FALSE(store->store_checkpoint(lease->job_id, 1, bytes).stored);
  EXPECT_EQ(event_count(), events);

  const auto downloaded = store->latest_checkpoint(lease->job_id);
  ASSERT_TRUE(downloaded);
  EXPECT_EQ(*downloaded, bytes);

  store->release(lease->job_id, 1);
  const auto resumed = store->lease("w2");
  ASSERT_TRUE(resumed->checkpoint);
  EXPECT_EQ(resumed->checkpoint->step, 50u);
  EXPECT_EQ(resumed->checkpoint->samples_done, 2u);
  EXPECT_EQ(resumed->samples_stored, 2u);
}

TEST_F(StoreTest, RefusesCorruptedAndForeignCheckpoints) {
  const SubmitResult sweep = store->submit_sweep(testing::small_sweep());
  const auto lease = store->lease("w");
  auto bytes = real_checkpoint(lease->spec, 10);
  bytes[bytes.size() / 2] ^= 0x5a;
  try {
    store->store_checkpoint(lease->job_id, 1, bytes);
    FAIL() << "a corrupted checkpoint was accepted";
  } catch (const UnprocessableError& error) {
    EXPECT_EQ(error.code(), "bad_checkpoint");
  }
  const json other_spec = store->job(sweep.job_ids[1]).spec;
  try {
    store->store_checkpoint(lease->job_id, 1, real_checkpoint(other_spec, 10));
    FAIL() << "a checkpoint of another job was accepted";
  } catch (const UnprocessableError& error) {
    EXPECT_EQ(error.code(), "checkpoint_mismatch");
  }
  EXPECT_FALSE(store->latest_checkpoint(lease->job_id));
}

TEST_F(StoreTest, RebuiltProjectionsEqualTheLiveOnes) {
  store->submit_sweep(testing::small_sweep());
  json wider = testing::small_sweep("wider");
  wider["grid"]["u"] = {0.2, 0.3};
  store->submit_sweep(wider);

  // A history with every kind of event: completion, release, expiry, failure, cancel.
  const auto a = store->lease("a");
  store->heartbeat(a->job_id, 1, 30, 0.3);
  store->store_samples(a->job_id, 1, fake_samples(0, 2));
  store->store_checkpoint(a->job_id, 1, real_checkpoint(a->spec, 50));
  store->release(a->job_id, 1);
  const auto a2 = store->lease("b");
  store->store_samples(a2->job_id, a2->attempt, fake_samples(1, 4));
  store->complete(a2->job_id, a2->attempt);
  const auto c = store->lease("c");
  clock.now += 100.0;
  store->expire_leases();
  const auto d = store->lease("d");
  store->fail(d->job_id, d->attempt, "diverged");
  const auto e = store->lease("e");
  store->cancel_job(e->job_id, "not needed");
  store->lease("f");

  const std::string live = store->projection_dump();
  EXPECT_NE(live.find("completed"), std::string::npos);
  const auto replayed = store->rebuild_projections();
  EXPECT_EQ(replayed, event_count());
  EXPECT_EQ(store->projection_dump(), live);

  // And after reopening the file, as --rebuild-projections does.
  open();
  store->rebuild_projections();
  EXPECT_EQ(store->projection_dump(), live);
  EXPECT_TRUE(store->latest_checkpoint(a->job_id));
}

TEST_F(StoreTest, RebuildStartsFromEmptyProjections) {
  store->submit_sweep(testing::small_sweep());
  const std::string live = store->projection_dump();
  {
    SqliteDatabase db(file.path());
    db.exec("UPDATE jobs SET state = 'failed'");  // projections are not protected
  }
  EXPECT_NE(store->projection_dump(), live);
  store->rebuild_projections();
  EXPECT_EQ(store->projection_dump(), live);
}

}  // namespace
}  // namespace shearflow
