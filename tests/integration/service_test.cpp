// Integration tests with real processes: shearflow-server on a loopback port,
// shearflow-worker processes, SIGKILLs, and the database checked afterwards.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <fstream>
#include <set>

#include "../server/decided_yield_sweep.hpp"
#include "cluster.hpp"
#include "json/spec_json.hpp"
#include "simulation.hpp"

namespace shearflow::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::vector<std::string> kFastUploads = {"--upload-interval", "0.2"};
const std::vector<std::string> kProjectionTables = {"events", "sweeps",  "sweep_jobs",
                                                    "jobs",   "samples", "latest_checkpoints"};

std::vector<std::string> flags(std::vector<std::string> first,
                               const std::vector<std::string>& more) {
  first.insert(first.end(), more.begin(), more.end());
  return first;
}

std::string test_name() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string(info->test_suite_name()) + "." + info->name();
}

bool all_jobs_in_state(const Cluster& cluster, const std::string& state) {
  const auto jobs = cluster.jobs();
  return !jobs.empty() && std::all_of(jobs.begin(), jobs.end(),
                                      [&](const json& job) { return job.at("state") == state; });
}

std::size_t count(const std::vector<std::string>& items, const std::string& item) {
  return static_cast<std::size_t>(std::count(items.begin(), items.end(), item));
}

// The job's samples are exactly 0 .. expected-1, and the event log holds each once.
void expect_samples_stored_once(const Cluster& cluster, const json& job) {
  const std::string id = job.at("id");
  const auto expected = job.at("samples_expected").get<std::size_t>();
  const auto samples = cluster.samples(id);
  ASSERT_EQ(samples.size(), expected) << "job " << id;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].at("index").get<std::size_t>(), i) << "job " << id;
  }
  std::size_t logged = 0;
  const json answer = cluster.get("/api/v1/jobs/" + id + "/events");  // outlives the loop
  for (const json& event : answer.at("events")) {
    if (event.at("type") == "samples_stored")
      logged += event.at("payload").at("count").get<std::size_t>();
  }
  EXPECT_EQ(logged, expected) << "job " << id << ": samples in the event log";
}

// The job's stored samples equal, bit for bit, an uninterrupted local run of its spec.
void expect_bit_identical_to_uninterrupted_run(const Cluster& cluster, const std::string& job_id) {
  const json job = cluster.job(job_id);
  const auto reference = cluster.reference_samples(job.at("spec"), job_id);
  const auto stored = cluster.samples(job_id);
  ASSERT_EQ(stored.size(), reference.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    ASSERT_EQ(stored[i], reference[i]) << "sample " << i << " differs from the uninterrupted run";
  }
}

TEST(Service, SweepCompletesWithTwoWorkersAndResubmittingCreatesNothing) {
  Cluster cluster(test_name());
  cluster.start_server();
  const json sweep = tiny_sweep("two workers", {0.364, 0.727}, 2, 300.0);
  const json first = cluster.submit(sweep);
  EXPECT_EQ(first.at("created"), 4);
  EXPECT_EQ(first.at("existing"), 0);

  ChildProcess& a = cluster.start_worker("a", kFastUploads);
  ChildProcess& b = cluster.start_worker("b", kFastUploads);
  ASSERT_TRUE(wait_until([&] { return all_jobs_in_state(cluster, "completed"); }, 120.0))
      << cluster.log_tail(a) << cluster.log_tail(b);

  for (const json& job : cluster.jobs()) {
    expect_samples_stored_once(cluster, job);
    EXPECT_EQ(count(cluster.event_types(job.at("id")), "job_completed"), 1u);
  }

  const json again = cluster.submit(sweep);
  EXPECT_EQ(again.at("created"), 0);
  EXPECT_EQ(again.at("existing"), 4);
  EXPECT_EQ(cluster.jobs().size(), 4u);

  // Idle workers stop cleanly on SIGTERM.
  a.signal(SIGTERM);
  b.signal(SIGTERM);
  EXPECT_EQ(a.wait(15.0), 0) << cluster.log_tail(a);
  EXPECT_EQ(b.wait(15.0), 0) << cluster.log_tail(b);
  for (const char* name : {"a", "b"}) {
    EXPECT_TRUE(fs::is_empty(cluster.spool_of(name))) << "spool of worker " << name;
  }
}

TEST(Service, KilledWorkersLeaseExpiresAndAnotherResumesFromCheckpointBitExactly) {
  Cluster cluster(test_name());
  // Leases short enough for a quick test, long enough that a worker on a loaded
  // machine (three heartbeats per lease) never loses one by being slow.
  cluster.start_server({"--lease-seconds", "3"});
  const json submitted = cluster.submit(tiny_sweep("kill a worker", {0.364}, 1, 16000.0));
  const std::string job_id = submitted.at("job_ids").at(0);

  ChildProcess& doomed = cluster.start_worker(
      "doomed", flags({"--once", "--checkpoint-interval", "0.3"}, kFastUploads));
  ASSERT_TRUE(wait_until(
      [&] {
        const json job = cluster.job(job_id);
        return job.at("checkpoint").is_object() && job.at("checkpoint").at("step").get<long>() > 0;
      },
      60.0))
      << cluster.log_tail(doomed);
  doomed.signal(SIGKILL);
  ASSERT_EQ(doomed.wait(10.0), 128 + SIGKILL);
  const json at_kill = cluster.job(job_id);
  ASSERT_NE(at_kill.at("state"), "completed") << "the job finished before the kill; make it longer";
  // Nobody tells the server; the lease runs out and the job goes back to the queue.
  ASSERT_TRUE(wait_until([&] { return cluster.job(job_id).at("state") == "queued"; }, 15.0));

  ChildProcess& heir = cluster.start_worker("heir", flags({"--once"}, kFastUploads));
  ASSERT_EQ(heir.wait(120.0), 0) << cluster.log_tail(heir);
  const json job = cluster.job(job_id);
  EXPECT_EQ(job.at("state"), "completed");
  EXPECT_EQ(job.at("attempt"), 2);
  const auto events = cluster.event_types(job_id);
  EXPECT_EQ(count(events, "lease_expired"), 1u);
  EXPECT_NE(heir.log().find("resumed from checkpoint"), std::string::npos) << heir.log();
  expect_samples_stored_once(cluster, job);
  expect_bit_identical_to_uninterrupted_run(cluster, job_id);
}

TEST(Service, AYieldRunEndedOnceDecidedCompletesWithItsSamplesBitExactly) {
  Cluster cluster(test_name());
  cluster.start_server();
  const json sweep = decided_yield_sweep({4e-3}, 1);  // strain 20 at t ~ 2500 of 100000
  const std::string job_id = cluster.submit(sweep).at("job_ids").at(0);
  ChildProcess& worker = cluster.start_worker("w", flags({"--once"}, kFastUploads));
  ASSERT_EQ(worker.wait(120.0), 0) << cluster.log_tail(worker);
  const json job = cluster.job(job_id);
  EXPECT_EQ(job.at("state"), "completed");
  const auto stored = job.at("samples_stored").get<std::size_t>();
  EXPECT_LT(stored, job.at("samples_expected").get<std::size_t>());
  EXPECT_EQ(job.at("checkpoint").at("samples_done").get<std::size_t>(), stored);
  EXPECT_LT(job.at("progress").at("time").get<double>(), 100000.0);
  EXPECT_GE(cluster.samples(job_id).back().at("strain").get<double>(), 20.0);
  expect_bit_identical_to_uninterrupted_run(cluster, job_id);
  const json strain = cluster.get("/api/v1/curves/strain?phi=0.9&L_y=16&aspect=0.6&dt=0.04");
  EXPECT_EQ(strain.at("series").at(0).at("outcome"), "flows");
}

TEST(Service, SignalledWorkerCheckpointsReleasesAndTheJobFinishesBitExactly) {
  Cluster cluster(test_name());
  cluster.start_server();
  const json submitted = cluster.submit(tiny_sweep("signal a worker", {0.727}, 1, 12000.0));
  const std::string job_id = submitted.at("job_ids").at(0);

  // A long checkpoint interval: the only checkpoint is the one the signal asks for.
  ChildProcess& first =
      cluster.start_worker("first", flags({"--checkpoint-interval", "600"}, kFastUploads));
  ASSERT_TRUE(
      wait_until([&] { return cluster.job(job_id).at("samples_stored").get<int>() >= 20; }, 60.0))
      << cluster.log_tail(first);
  first.signal(SIGUSR1);
  ASSERT_EQ(first.wait(30.0), 0) << cluster.log_tail(first);
  const json released = cluster.job(job_id);
  ASSERT_EQ(released.at("state"), "queued") << cluster.log_tail(first);
  ASSERT_TRUE(released.at("checkpoint").is_object());
  EXPECT_EQ(released.at("checkpoint").at("samples_done"), released.at("samples_stored"));
  EXPECT_EQ(count(cluster.event_types(job_id), "lease_released"), 1u);
  EXPECT_TRUE(fs::is_empty(cluster.spool_of("first")));

  ChildProcess& second = cluster.start_worker("second", flags({"--once"}, kFastUploads));
  ASSERT_EQ(second.wait(120.0), 0) << cluster.log_tail(second);
  EXPECT_EQ(cluster.job(job_id).at("state"), "completed");
  EXPECT_NE(second.log().find("resumed from checkpoint"), std::string::npos) << second.log();
  expect_samples_stored_once(cluster, cluster.job(job_id));
  expect_bit_identical_to_uninterrupted_run(cluster, job_id);
}

TEST(Service, ResubmittedWithLaterTEndTheJobContinuesBitExactlyFromWhereItStopped) {
  Cluster cluster(test_name());
  cluster.start_server();
  const json first = cluster.submit(tiny_sweep("extend", {0.364}, 1, 400.0));
  const std::string job_id = first.at("job_ids").at(0);
  ChildProcess& worker = cluster.start_worker("w", kFastUploads);
  ASSERT_TRUE(wait_until([&] { return cluster.job(job_id).at("state") == "completed"; }, 60.0))
      << cluster.log_tail(worker);
  const json short_run = cluster.job(job_id);
  ASSERT_EQ(short_run.at("checkpoint").at("time"), 400.0) << "the final state is checkpointed";
  const auto first_samples = cluster.samples(job_id);

  // The same trajectory to t_end 800: one job, extended, not a second one from t = 0.
  const json longer = cluster.submit(tiny_sweep("extend", {0.364}, 1, 800.0));
  EXPECT_EQ(longer.at("created"), 0);
  EXPECT_EQ(longer.at("existing"), 1);
  EXPECT_EQ(longer.at("extended"), 1);
  EXPECT_EQ(longer.at("job_ids").at(0), job_id);
  EXPECT_EQ(cluster.jobs().size(), 1u);
  ASSERT_TRUE(wait_until(
      [&] {
        return cluster.job(job_id).at("state") == "completed" &&
               cluster.job(job_id).at("progress").at("t_end") == 800.0;
      },
      60.0))
      << cluster.log_tail(worker);
  EXPECT_NE(worker.log().find("resumed from checkpoint"), std::string::npos) << worker.log();
  expect_samples_stored_once(cluster, cluster.job(job_id));
  const auto samples = cluster.samples(job_id);
  for (std::size_t i = 0; i < first_samples.size(); ++i) EXPECT_EQ(samples[i], first_samples[i]);
  expect_bit_identical_to_uninterrupted_run(cluster, job_id);

  // A shorter t_end is covered already: nothing changes.
  const json shorter = cluster.submit(tiny_sweep("extend", {0.364}, 1, 200.0));
  EXPECT_EQ(shorter.at("extended"), 0);
  EXPECT_EQ(cluster.job(job_id).at("progress").at("t_end"), 800.0);
  EXPECT_EQ(cluster.job(job_id).at("state"), "completed");
}

TEST(Service, ExtendedWhileRunningTheJobRunsOnToTheLaterTEndBitExactly) {
  Cluster cluster(test_name());
  cluster.start_server();
  const json first = cluster.submit(tiny_sweep("extend running", {0.727}, 1, 20000.0));
  const std::string job_id = first.at("job_ids").at(0);
  ChildProcess& worker = cluster.start_worker("w", kFastUploads);
  ASSERT_TRUE(
      wait_until([&] { return cluster.job(job_id).at("samples_stored").get<int>() >= 5; }, 60.0))
      << cluster.log_tail(worker);
  EXPECT_EQ(cluster.submit(tiny_sweep("extend running", {0.727}, 1, 24000.0)).at("extended"), 1);
  ASSERT_EQ(cluster.job(job_id).at("state"), "running") << "extended while the worker runs it";
  ASSERT_TRUE(wait_until([&] { return cluster.job(job_id).at("state") == "completed"; }, 120.0))
      << cluster.log_tail(worker);
  EXPECT_EQ(cluster.job(job_id).at("progress").at("t_end"), 24000.0);
  // The worker's complete at the old t_end handed the job back instead; the next lease
  // ran it on from the final checkpoint.
  const auto events = cluster.event_types(job_id);
  EXPECT_EQ(count(events, "lease_released"), 1u);
  EXPECT_EQ(count(events, "job_leased"), 2u);
  EXPECT_EQ(count(events, "job_completed"), 1u);
  EXPECT_EQ(cluster.job(job_id).at("failed_attempts"), 0);
  expect_samples_stored_once(cluster, cluster.job(job_id));
  expect_bit_identical_to_uninterrupted_run(cluster, job_id);
}

TEST(Service, KilledServerLosesNothingAcknowledgedAndWorkersCarryOn) {
  Cluster cluster(test_name());
  cluster.start_server();
  const json submitted = cluster.submit(tiny_sweep("kill the server", {0.364, 0.727}, 1, 12000.0));
  ChildProcess& a =
      cluster.start_worker("a", flags({"--once", "--checkpoint-interval", "0.5"}, kFastUploads));
  ChildProcess& b =
      cluster.start_worker("b", flags({"--once", "--checkpoint-interval", "0.5"}, kFastUploads));
  ASSERT_TRUE(wait_until(
      [&] {
        const auto jobs = cluster.jobs();
        return std::all_of(jobs.begin(), jobs.end(), [](const json& job) {
          return job.at("state") == "running" && job.at("samples_stored").get<int>() >= 5;
        });
      },
      60.0))
      << cluster.log_tail(a) << cluster.log_tail(b);

  cluster.server().signal(SIGKILL);
  ASSERT_EQ(cluster.server().wait(10.0), 128 + SIGKILL);
  // What the server had committed (and so possibly acknowledged) when it died.
  const fs::path snapshot = cluster.work() / "snapshot";
  fs::create_directories(snapshot);
  for (const char* suffix : {"", "-wal", "-shm"}) {
    const fs::path file = cluster.db().string() + suffix;
    if (fs::exists(file)) fs::copy_file(file, snapshot / ("shearflow.db" + std::string(suffix)));
  }
  const std::string before = cluster.dump_tables(snapshot / "shearflow.db", {"samples"});
  ASSERT_NE(before.find("'samples'"), std::string::npos);

  std::this_thread::sleep_for(std::chrono::seconds(2));  // the workers spool meanwhile
  cluster.start_server();
  EXPECT_EQ(a.wait(120.0), 0) << cluster.log_tail(a);
  EXPECT_EQ(b.wait(120.0), 0) << cluster.log_tail(b);

  ASSERT_TRUE(all_jobs_in_state(cluster, "completed"));
  const std::string after = cluster.dump_tables(cluster.db(), {"samples"});
  // Every row stored before the kill is still there, unchanged.
  std::istringstream rows(before);
  std::size_t row_count = 0;
  for (std::string row; std::getline(rows, row);) {
    EXPECT_NE(after.find(row + "\n"), std::string::npos)
        << "lost or changed: " << row.substr(0, 120);
    ++row_count;
  }
  EXPECT_GT(row_count, 10u);
  for (const json& job : cluster.jobs()) {
    EXPECT_EQ(job.at("attempt"), 1) << "the workers kept their leases across the restart";
    expect_samples_stored_once(cluster, job);
  }
  EXPECT_NE(a.log().find("unreachable") + b.log().find("unreachable"), 2 * std::string::npos);
  expect_bit_identical_to_uninterrupted_run(cluster, submitted.at("job_ids").at(0));
}

TEST(Service, StaleAttemptGets409AndMissingTokenGets401) {
  Cluster cluster(test_name());
  cluster.start_server({"--lease-seconds", "2"});
  const json spec_json = tiny_sweep("fencing", {0.364}, 1, 100.0);
  const std::string job_id = cluster.submit(spec_json).at("job_ids").at(0);
  auto worker = cluster.worker_client();
  const json lease_request = {{"worker", "test"}};

  // Without a token, with a wrong one, with the wrong scope.
  EXPECT_EQ(cluster.anonymous().post_json("/api/v1/leases", lease_request.dump()).status, 401);
  EXPECT_EQ(net::HttpClient(cluster.url(), "wrong")
                .post_json("/api/v1/leases", lease_request.dump())
                .status,
            401);
  EXPECT_EQ(cluster.anonymous().post_json("/api/v1/sweeps", spec_json.dump()).status, 401);
  EXPECT_EQ(worker.post_json("/api/v1/sweeps", spec_json.dump()).status, 403);
  EXPECT_EQ(cluster.anonymous()
                .post_json("/api/v1/jobs/" + job_id + "/samples",
                           json{{"attempt", 1}, {"samples", json::array()}}.dump())
                .status,
            401);

  auto first = worker.post_json("/api/v1/leases", lease_request.dump());
  ASSERT_EQ(first.status, 200) << first.body;
  ASSERT_EQ(json::parse(first.body).at("attempt"), 1);
  ASSERT_TRUE(wait_until([&] { return cluster.job(job_id).at("state") == "queued"; }, 10.0));
  auto second = worker.post_json("/api/v1/leases", lease_request.dump());
  ASSERT_EQ(second.status, 200) << second.body;
  const json lease = json::parse(second.body);
  ASSERT_EQ(lease.at("attempt"), 2);

  // Real uploads, but under attempt 1.
  const ExperimentSpec spec = spec_from_json(lease.at("spec"));
  Simulation simulation(spec);
  json samples = json::array();
  simulation.advance(spec.steps_per_sample(),
                     [&](const Sample& s) { samples.push_back(sample_to_json(s)); });
  ASSERT_EQ(samples.size(), 1u);
  const auto checkpoint = simulation.checkpoint();
  const std::string job = "/api/v1/jobs/" + job_id;
  EXPECT_EQ(
      worker.post_json(job + "/samples", json{{"attempt", 1}, {"samples", samples}}.dump()).status,
      409);
  EXPECT_EQ(worker.put_binary(job + "/checkpoint?attempt=1", checkpoint).status, 409);
  EXPECT_EQ(
      worker.post_json(job + "/heartbeat", json{{"attempt", 1}, {"step", 1}, {"time", 0.01}}.dump())
          .status,
      409);
  EXPECT_EQ(worker.post_json(job + "/release", json{{"attempt", 1}}.dump()).status, 409);
  EXPECT_EQ(worker.post_json(job + "/complete", json{{"attempt", 1}}.dump()).status, 409);
  const json unchanged = cluster.job(job_id);
  EXPECT_EQ(unchanged.at("samples_stored"), 0);
  EXPECT_TRUE(unchanged.at("checkpoint").is_null());
  EXPECT_EQ(unchanged.at("attempt"), 2);

  // The same uploads under the current attempt are taken, once (the heartbeat keeps
  // the short lease alive).
  auto heartbeat = worker.post_json(job + "/heartbeat",
                                    json{{"attempt", 2}, {"step", 1}, {"time", 0.01}}.dump());
  EXPECT_EQ(heartbeat.status, 200) << heartbeat.body;
  auto stored =
      worker.post_json(job + "/samples", json{{"attempt", 2}, {"samples", samples}}.dump());
  EXPECT_EQ(stored.status, 200) << stored.body;
  auto again =
      worker.post_json(job + "/samples", json{{"attempt", 2}, {"samples", samples}}.dump());
  ASSERT_EQ(again.status, 200) << again.body;
  EXPECT_EQ(json::parse(again.body).at("duplicates"), 1);
  EXPECT_EQ(cluster.job(job_id).at("samples_stored"), 1);
}

TEST(Service, FrozenWorkerLosesItsLeaseGets409AndAbandonsTheJob) {
  Cluster cluster(test_name());
  cluster.start_server({"--lease-seconds", "3"});
  const std::string job_id =
      cluster.submit(tiny_sweep("freeze a worker", {0.364}, 1, 12000.0)).at("job_ids").at(0);
  ChildProcess& frozen = cluster.start_worker(
      "frozen", flags({"--once", "--checkpoint-interval", "0.3"}, kFastUploads));
  ASSERT_TRUE(wait_until([&] { return cluster.job(job_id).at("checkpoint").is_object(); }, 60.0))
      << cluster.log_tail(frozen);
  frozen.signal(SIGSTOP);
  ASSERT_TRUE(wait_until([&] { return cluster.job(job_id).at("state") == "queued"; }, 15.0));

  ChildProcess& heir = cluster.start_worker("heir", flags({"--once"}, kFastUploads));
  ASSERT_TRUE(wait_until([&] { return cluster.job(job_id).at("attempt") == 2; }, 15.0));
  frozen.signal(SIGCONT);
  EXPECT_EQ(frozen.wait(30.0), 0) << cluster.log_tail(frozen);
  EXPECT_NE(frozen.log().find("lease lost"), std::string::npos) << cluster.log_tail(frozen);
  EXPECT_TRUE(fs::is_empty(cluster.spool_of("frozen"))) << "the lost lease's spool is dropped";

  ASSERT_EQ(heir.wait(120.0), 0) << cluster.log_tail(heir);
  const json job = cluster.job(job_id);
  EXPECT_EQ(job.at("state"), "completed");
  EXPECT_EQ(job.at("attempt"), 2);
  expect_samples_stored_once(cluster, job);
  expect_bit_identical_to_uninterrupted_run(cluster, job_id);
}

TEST(Service, ProjectionsRebuiltFromTheEventsEqualTheLiveOnes) {
  Cluster cluster(test_name());
  cluster.start_server({"--lease-seconds", "3"});
  // Jobs of 1.5e6 steps (seconds each): at 1500 a fast machine finished the first before
  // the second worker had leased the other, and the two were never running at once.
  cluster.submit(tiny_sweep("rebuild", {0.364, 0.727}, 1, 15000.0));
  // A history with checkpoints, a release and an expired lease, then completion.
  ChildProcess& released =
      cluster.start_worker("released", flags({"--checkpoint-interval", "0.3"}, kFastUploads));
  ChildProcess& killed =
      cluster.start_worker("killed", flags({"--checkpoint-interval", "0.3"}, kFastUploads));
  ASSERT_TRUE(wait_until(
      [&] {
        const auto jobs = cluster.jobs();
        return std::all_of(jobs.begin(), jobs.end(), [](const json& job) {
          return job.at("state") == "running" && job.at("samples_stored").get<int>() >= 5;
        });
      },
      60.0))
      << cluster.log_tail(released) << cluster.log_tail(killed);
  released.signal(SIGTERM);
  killed.signal(SIGKILL);
  EXPECT_EQ(released.wait(30.0), 0) << cluster.log_tail(released);
  ChildProcess& finisher = cluster.start_worker("finisher", kFastUploads);
  ASSERT_TRUE(wait_until([&] { return all_jobs_in_state(cluster, "completed"); }, 120.0))
      << cluster.log_tail(finisher);
  finisher.signal(SIGTERM);
  EXPECT_EQ(finisher.wait(15.0), 0);
  cluster.server().signal(SIGTERM);
  ASSERT_EQ(cluster.server().wait(15.0), 0) << cluster.log_tail(cluster.server());

  const std::string live = cluster.dump_tables(cluster.db(), kProjectionTables);
  ASSERT_NE(live.find("lease_expired"), std::string::npos);
  ASSERT_NE(live.find("lease_released"), std::string::npos);
  ChildProcess rebuild(
      {binary("shearflow-server"), "--db", cluster.db().string(), "--rebuild-projections"}, {},
      cluster.work() / "rebuild.log");
  ASSERT_EQ(rebuild.wait(60.0), 0) << rebuild.log();
  const std::string rebuilt = cluster.dump_tables(cluster.db(), kProjectionTables);
  EXPECT_TRUE(live == rebuilt) << "projections differ after the rebuild; see " << cluster.work();
  if (live != rebuilt) {
    std::ofstream(cluster.work() / "live.txt") << live;
    std::ofstream(cluster.work() / "rebuilt.txt") << rebuilt;
  }
}

}  // namespace
}  // namespace shearflow::testing
