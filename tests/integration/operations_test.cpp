// What an operator meets beyond one machine, with real processes: preempted workers
// (and a preempted server) never fail a job that keeps advancing, a cancelled or failed
// job is put back with `shearflow retry` and resumes where it stopped, and a backup taken
// while a worker uploads holds everything acknowledged before it.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "fault_support.hpp"

namespace shearflow::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::mt19937& chance() {
  static std::mt19937 generator(20261215);
  return generator;
}

double uniform(double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(chance());
}

std::size_t count_of(const std::vector<std::string>& types, const std::string& type) {
  return static_cast<std::size_t>(std::count(types.begin(), types.end(), type));
}

// How many leases a job has lost so far.
std::size_t lost_leases(const Cluster& cluster, const json& job) {
  return count_of(cluster.event_types(job.at("id")), "lease_expired");
}

// The most leases any one job of the cluster has lost so far.
std::size_t most_lost_leases(const Cluster& cluster) {
  std::size_t most = 0;
  for (const json& job : cluster.jobs()) most = std::max(most, lost_leases(cluster, job));
  return most;
}

// The slot whose worker holds the running job that has lost the most leases (so that the
// kills gather on one job), or a slot at random when no worker holds one.
int slot_to_kill(const Cluster& cluster) {
  std::size_t most = 0;
  int slot = std::uniform_int_distribution<int>(0, 1)(chance());
  try {
    for (const json& job : cluster.jobs()) {
      if (job.at("state") != "running" || job.at("worker").is_null()) continue;
      const std::string worker = job.at("worker");
      const std::size_t lost = lost_leases(cluster, job);
      if (lost >= most && (worker == "slot0" || worker == "slot1")) {
        most = lost;
        slot = worker == "slot0" ? 0 : 1;
      }
    }
  } catch (const std::runtime_error&) {
    // The server may be restarting (no connection, or no answer yet): kill at random.
  }
  return slot;
}

// Runs a command to its end, its output in `log`; returns the exit status and the output.
std::pair<int, std::string> run_to_end(const std::vector<std::string>& argv,
                                       const std::map<std::string, std::string>& env,
                                       const fs::path& log, double timeout_seconds = 120.0) {
  ChildProcess process(argv, env, log);
  const auto status = process.wait(timeout_seconds);
  return {status.value_or(-1), process.log()};
}

TEST(Operations, SlowPreemptedOftenWithTheDefaultMaxAttemptsEveryJobStillCompletesBitExactly) {
  Cluster cluster(current_test_name());
  // Short leases so that a killed worker's job is soon free; --max-attempts is left at
  // its default (5): a job that loses more leases than that must still complete, since
  // each of those attempts stored a new checkpoint or new samples.
  const std::vector<std::string> server_flags = {"--lease-seconds", "1"};
  cluster.start_server(server_flags);
  // Long enough that, even on an idle machine, one job is killed more often than
  // --max-attempts before it completes: the kills go on until one has been, and hit the
  // worker that holds the job nearest to it.
  const json submitted = cluster.submit(tiny_sweep("preempted", {0.364, 0.727}, 1, 192000.0));
  const auto worker_flags = joined({"--checkpoint-interval", "0.3"}, kFastUploads);

  constexpr int kMaxKills = 60;
  int worker_kills = 0;
  int server_kills = 0;
  std::vector<ChildProcess*> slots;
  for (int slot = 0; slot < 2; ++slot) {
    slots.push_back(&cluster.start_worker("slot" + std::to_string(slot), worker_flags));
  }
  auto done = [&] {
    try {
      return all_jobs_completed(cluster);
    } catch (const net::HttpTransportError&) {
      return false;
    }
  };
  auto proven = [&] {
    try {
      return most_lost_leases(cluster) > 5;
    } catch (const std::runtime_error&) {
      return false;  // the server may be restarting; ask after the next kill
    }
  };
  while (worker_kills + server_kills < kMaxKills && !done() && !proven()) {
    // Long enough for a fresh worker to lease, resume and store something: a
    // preemption, not a crash loop.
    sleep_seconds(uniform(0.8, 2.0));
    if ((worker_kills + server_kills) % 6 == 5) {
      cluster.server().signal(SIGKILL);
      ASSERT_EQ(cluster.server().wait(10.0), 128 + SIGKILL);
      ++server_kills;
      sleep_seconds(uniform(0.0, 0.5));
      cluster.start_server(server_flags);
      continue;
    }
    const int slot = slot_to_kill(cluster);
    slots[slot]->signal(SIGKILL);
    ASSERT_EQ(slots[slot]->wait(10.0), 128 + SIGKILL);
    ++worker_kills;
    slots[slot] = &cluster.start_worker("slot" + std::to_string(slot), worker_flags);
  }
  ASSERT_TRUE(wait_until(done, 300.0))
      << cluster.log_tail(*slots[0]) << cluster.log_tail(*slots[1]);
  report("preemption_worker_kills", worker_kills);
  report("preemption_server_kills", server_kills);

  std::size_t most_lost = 0;
  std::int64_t attempts = 0;
  for (const json& job : cluster.jobs()) {
    EXPECT_EQ(job.at("state"), "completed");
    attempts += job.at("attempt").get<std::int64_t>();
    const auto types = cluster.event_types(job.at("id"));
    EXPECT_EQ(count_of(types, "job_failed"), 0u);
    most_lost = std::max(most_lost, count_of(types, "lease_expired"));
    expect_samples_stored_once(cluster, job);
  }
  report("preemption_attempts", attempts);
  report("preemption_most_lost_leases_of_one_job", static_cast<long long>(most_lost));
  EXPECT_GT(most_lost, 5u)
      << "no job lost more leases than --max-attempts: the test proves nothing; kill more often";
  for (const json& id : submitted.at("job_ids")) {
    expect_bit_identical_to_uninterrupted_run(cluster, id.get<std::string>());
  }
}

TEST(Operations, ACancelledJobIsRetriedWithTheCliAndResumesFromItsCheckpointBitExactly) {
  Cluster cluster(current_test_name());
  cluster.start_server({"--lease-seconds", "5"});
  // Long enough (2-3 s of one core) that the job is still running when the first
  // checkpoint has arrived and the test cancels it: at t_end 3000 it could complete first.
  const json sweep = tiny_sweep("retry", {0.364}, 1, 20000.0);
  const std::string job_id = cluster.submit(sweep).at("job_ids").at(0);
  ChildProcess& first =
      cluster.start_worker("first", joined({"--checkpoint-interval", "0.3"}, kFastUploads));
  ASSERT_TRUE(wait_until([&] { return !cluster.job(job_id).at("checkpoint").is_null(); }, 60.0))
      << cluster.log_tail(first);
  auto cancelled = cluster.admin().post_json("/api/v1/jobs/" + job_id + "/cancel", "{}");
  ASSERT_EQ(cancelled.status, 200) << cancelled.body;
  first.signal(SIGKILL);
  first.wait(10.0);
  const json stopped = cluster.job(job_id);
  ASSERT_EQ(stopped.at("state"), "cancelled");
  const auto checkpoint_step = stopped.at("checkpoint").at("step").get<std::uint64_t>();

  // Resubmitting does not run it again, and says what does.
  const fs::path sweep_file = cluster.work() / "sweep.json";
  std::ofstream(sweep_file) << sweep.dump();
  const std::map<std::string, std::string> admin_env = {
      {"SHEARFLOW_ADMIN_TOKEN", Cluster::kAdminToken}};
  const auto [submit_status, submit_output] =
      run_to_end({binary("shearflow"), "submit", "--server", cluster.url(), sweep_file.string()},
                 admin_env, cluster.work() / "submit.log");
  ASSERT_EQ(submit_status, 0) << submit_output;
  EXPECT_NE(submit_output.find("shearflow retry --server " + cluster.url() + " --sweep"),
            std::string::npos)
      << submit_output;

  const auto [bad_status, bad_output] =
      run_to_end({binary("shearflow"), "retry", "--server", cluster.url(), "no-such-job"},
                 admin_env, cluster.work() / "retry-bad.log");
  EXPECT_EQ(bad_status, 1);
  EXPECT_NE(bad_output.find("404"), std::string::npos) << bad_output;
  EXPECT_NE(bad_output.find("no-such-job"), std::string::npos) << bad_output;
  const auto [status, output] =
      run_to_end({binary("shearflow"), "retry", "--server", cluster.url(), job_id}, admin_env,
                 cluster.work() / "retry.log");
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("1 jobs queued again, 0 skipped"), std::string::npos) << output;
  EXPECT_EQ(cluster.job(job_id).at("state"), "queued");

  ChildProcess& second = cluster.start_worker("second", joined({"--once"}, kFastUploads));
  EXPECT_EQ(second.wait(120.0), 0) << cluster.log_tail(second);
  const json job = cluster.job(job_id);
  EXPECT_EQ(job.at("state"), "completed");
  EXPECT_NE(second.log().find("resumed from checkpoint at step " + std::to_string(checkpoint_step)),
            std::string::npos)
      << cluster.log_tail(second);
  expect_samples_stored_once(cluster, job);
  expect_bit_identical_to_uninterrupted_run(cluster, job_id);
}

TEST(Operations, ABackupUnderLoadHoldsEveryAcknowledgedSampleAndRebuildsIdentically) {
  Cluster cluster(current_test_name());
  cluster.start_server({"--lease-seconds", "10"});
  const json submitted = cluster.submit(tiny_sweep("backup", {0.364, 0.727}, 1, 1.0e6));
  ChildProcess& a =
      cluster.start_worker("a", joined({"--checkpoint-interval", "0.3"}, kFastUploads));
  ChildProcess& b =
      cluster.start_worker("b", joined({"--checkpoint-interval", "0.3"}, kFastUploads));
  ASSERT_TRUE(wait_until(
      [&] {
        for (const json& job : cluster.jobs()) {
          if (job.at("samples_stored").get<int>() < 20) return false;
        }
        return true;
      },
      90.0))
      << cluster.log_tail(a) << cluster.log_tail(b);

  // Acknowledged: what the server answers with before the backup starts.
  std::map<std::string, std::vector<json>> acknowledged;
  for (const json& id : submitted.at("job_ids")) acknowledged[id] = cluster.samples(id);
  const fs::path copy = cluster.work() / "backup.db";
  const auto [status, output] = run_to_end(
      {binary("shearflow-server"), "backup", "--db", cluster.db().string(), "--out", copy.string()},
      {}, cluster.work() / "backup.log");
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("quick_check ok"), std::string::npos) << output;
  std::size_t before = 0;
  for (const auto& [id, samples] : acknowledged) before += samples.size();
  // The workers upload on, unhindered (the copy's many-step interleaving with a writer is
  // Backup.CopiesALiveDatabase... in tests/server).
  EXPECT_TRUE(wait_until(
      [&] {
        std::size_t now = 0;
        for (const json& id : submitted.at("job_ids")) now += cluster.samples(id).size();
        return now > before;
      },
      20.0));
  report("backup_samples_acknowledged_before", static_cast<long long>(before));

  for (const auto& [id, samples] : acknowledged) {
    const std::string copied = sqlite_query(
        copy, "SELECT data FROM samples WHERE job_id = '" + id + "' ORDER BY sample_index");
    std::vector<json> rows;
    std::istringstream lines(copied);
    for (std::string line; std::getline(lines, line);) rows.push_back(json::parse(line));
    ASSERT_GE(rows.size(), samples.size()) << "job " << id << ": acknowledged samples missing";
    for (std::size_t i = 0; i < samples.size(); ++i) {
      ASSERT_EQ(rows[i], samples[i]) << "sample " << i << " of job " << id;
    }
  }
  expect_database_consistent(copy);
  const auto [rebuild_status, rebuild_output] =
      run_to_end({binary("shearflow-server"), "--db", copy.string(), "--rebuild-projections"}, {},
                 cluster.work() / "rebuild.log");
  ASSERT_EQ(rebuild_status, 0) << rebuild_output;
  EXPECT_NE(rebuild_output.find("identical to the previous projections"), std::string::npos)
      << rebuild_output;
}

}  // namespace
}  // namespace shearflow::testing
