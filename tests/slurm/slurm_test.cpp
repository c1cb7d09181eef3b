// Workers on a real Slurm cluster: tests/slurm/slurm_up.sh brings up slurmctld and
// slurmd on this machine (root only), the real shearflow-server runs on loopback, and
// the workers are array tasks of scripts/slurm-workers.sbatch, signalled and timed out
// by Slurm itself.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "cluster.hpp"
#include "fault_support.hpp"

namespace shearflow::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kSlurmDirectory = fs::path(SHEARFLOW_TEST_WORK_DIR) / "slurm-daemons";
const fs::path kScript = fs::path(SHEARFLOW_SOURCE_DIR) / "scripts" / "slurm-workers.sbatch";
const fs::path kSlurmScripts = fs::path(SHEARFLOW_SOURCE_DIR) / "tests" / "slurm";
// An idle array task leaves after this many seconds without a job.
constexpr int kExitWhenIdleSeconds = 5;

struct CommandResult {
  int status = 0;
  std::string output;  // stdout and stderr
};

// Runs a shell command and returns its status and output.
CommandResult shell(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run: " + command);
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) {
    result.output.append(buffer, n);
  }
  const int status = ::pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return result;
}

// wait_until at the pace of the Slurm tools: asks once a second, each answer a fork.
bool poll_until(const std::function<bool()>& condition, double timeout_seconds) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_seconds));
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  return condition();
}

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// The one daemon pair of the whole test program: up before the first test, down after
// the last.
class SlurmEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    if (::geteuid() != 0) {
      skip_reason_ = "not root: slurmctld and slurmd must run as root here";
      return;
    }
    fs::create_directories(kSlurmDirectory);
    const auto up = shell("bash '" + (kSlurmScripts / "slurm_up.sh").string() + "' '" +
                          kSlurmDirectory.string() + "'");
    up_output_ = up.output;
    if (up.status != 0) {
      failure_ = "tests/slurm/slurm_up.sh failed:\n" + up.output;
      return;
    }
    ::setenv("SLURM_CONF", (kSlurmDirectory / "slurm.conf").c_str(), 1);
    started_ = true;
  }
  void TearDown() override {
    if (!started_) return;
    shell("bash '" + (kSlurmScripts / "slurm_down.sh").string() + "' '" + kSlurmDirectory.string() +
          "'");
  }
  static const std::string& skip_reason() { return skip_reason_; }
  static const std::string& failure() { return failure_; }

 private:
  static inline std::string skip_reason_;
  static inline std::string failure_;
  std::string up_output_;
  bool started_ = false;
};

// Skips when not root, fails when Slurm could not be brought up, else starts the server.
class Slurm : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!SlurmEnvironment::skip_reason().empty()) {
      GTEST_SKIP() << "Slurm tests skipped: " << SlurmEnvironment::skip_reason();
    }
    ASSERT_TRUE(SlurmEnvironment::failure().empty()) << SlurmEnvironment::failure();
    cluster_ = std::make_unique<Cluster>(current_test_name());
    cluster_->start_server();
    // What the array tasks read (sbatch passes the whole environment on).
    ::setenv("SHEARFLOW_WORKER_TOKEN", Cluster::kWorkerToken, 1);
    ::setenv("SHEARFLOW_BIN", SHEARFLOW_BIN_DIR, 1);
    ::setenv("SHEARFLOW_SPOOL", (cluster_->work() / "spool").c_str(), 1);
    ::setenv("SHEARFLOW_EXIT_WHEN_IDLE", std::to_string(kExitWhenIdleSeconds).c_str(), 1);
    ::setenv("SHEARFLOW_CHECKPOINT_INTERVAL", "600", 1);  // only signals checkpoint
  }
  void TearDown() override {
    for (const std::string& id : arrays_) shell("scancel --full '" + id + "'");
    cluster_.reset();
  }

  // sbatch of the project's script with `options`; the array job's id.
  std::string submit_array(const std::string& options) {
    const auto result =
        shell("sbatch --parsable --chdir='" + cluster_->work().string() + "' --output='" +
              (cluster_->work() / "slurm-%A_%a.out").string() + "' --open-mode=append " + options +
              " '" + kScript.string() + "' " + cluster_->url());
    if (result.status != 0) throw std::runtime_error("sbatch failed: " + result.output);
    const std::string id = trimmed(result.output).substr(0, trimmed(result.output).find(';'));
    arrays_.push_back(id);
    return id;
  }

  // The array's jobs that squeue still lists (pending, running, completing).
  std::string squeue(const std::string& id) const {
    return trimmed(shell("squeue -h -j '" + id + "' -o '%i %T'").output);
  }
  // A field of `scontrol show job` (JobState, Restarts, ...) of one array task.
  std::string task_field(const std::string& task, const std::string& field) const {
    const std::string text = shell("scontrol -o show job '" + task + "'").output;
    const auto at = text.find(" " + field + "=");
    if (at == std::string::npos) return "";
    const auto begin = at + field.size() + 2;
    return text.substr(begin, text.find(' ', begin) - begin);
  }
  // The batch output of every array task, for failure messages.
  std::string task_logs() const {
    std::string logs = "squeue:\n" + shell("squeue").output;
    for (const auto& entry : fs::directory_iterator(cluster_->work())) {
      if (entry.path().filename().string().starts_with("slurm-")) {
        std::ifstream in(entry.path());
        std::stringstream text;
        text << in.rdbuf();
        std::string tail = text.str();
        if (tail.size() > 3000) tail = tail.substr(tail.size() - 3000);
        logs += "--- " + entry.path().filename().string() + "\n" + tail;
      }
    }
    return logs;
  }
  // The worker named in each job_leased event, in order.
  std::vector<std::string> leasing_workers(const std::string& job_id) const {
    std::vector<std::string> workers;
    const json answer = cluster_->get("/api/v1/jobs/" + job_id + "/events");
    for (const json& event : answer.at("events")) {
      if (event.at("type") == "job_leased") workers.push_back(event.at("payload").at("worker"));
    }
    return workers;
  }
  int samples_stored(const std::string& job_id) const {
    return cluster_->job(job_id).at("samples_stored").get<int>();
  }

  std::unique_ptr<Cluster> cluster_;
  std::vector<std::string> arrays_;
};

TEST_F(Slurm, AnArrayFromShearflowSlurmFinishesTheSweepBitExactlyAndLeavesWhenIdle) {
  const json submitted = cluster_->submit(tiny_sweep("slurm sweep", {0.1, 0.3, 0.727}, 1, 300.0));
  ASSERT_EQ(submitted.at("job_ids").size(), 3u);

  // Three queued jobs, at most two tasks: --array=1-2; a 30-minute limit warns 120 s early.
  const std::string slurm_command = binary("shearflow") + " slurm --server " + cluster_->url() +
                                    " --max-tasks 2 --time-limit 30 --script " + kScript.string();
  const auto printed = shell(slurm_command);
  ASSERT_EQ(printed.status, 0) << printed.output;
  EXPECT_EQ(trimmed(printed.output), "sbatch --array=1-2 --time=30 --signal=B:USR1@120 " +
                                         kScript.string() + " " + cluster_->url());
  const auto started =
      shell("cd '" + cluster_->work().string() + "' && " + slurm_command + " --submit");
  ASSERT_EQ(started.status, 0) << started.output;
  const auto at = started.output.find("Submitted batch job ");
  ASSERT_NE(at, std::string::npos) << started.output;
  const std::string array_id = trimmed(started.output.substr(at + 20));
  arrays_.push_back(array_id);

  ASSERT_TRUE(poll_until([&] { return all_jobs_completed(*cluster_); }, 300.0)) << task_logs();
  for (const json& job : cluster_->jobs()) {
    const std::string job_id = job.at("id");
    for (const std::string& worker : leasing_workers(job_id)) {
      EXPECT_TRUE(worker.starts_with("slurm-" + array_id + "-")) << worker;
    }
    expect_samples_stored_once(*cluster_, cluster_->job(job_id));
    expect_bit_identical_to_uninterrupted_run(*cluster_, job_id);
  }
  // Nothing left to lease: both tasks leave by themselves.
  EXPECT_TRUE(poll_until([&] { return squeue(array_id).empty(); }, kExitWhenIdleSeconds + 60.0))
      << task_logs();
  EXPECT_EQ(task_field(array_id + "_1", "JobState"), "COMPLETED") << task_logs();
  EXPECT_EQ(task_field(array_id + "_2", "JobState"), "COMPLETED") << task_logs();
}

TEST_F(Slurm, ATaskSentUsr1CheckpointsReleasesRequeuesItselfAndTheJobResumesBitExactly) {
  // Long enough (2e7 steps of the tiny cell, tens of seconds) that the job is still
  // running when the signal comes: at 2e6 steps the faster kernel finished it first.
  const json submitted = cluster_->submit(tiny_sweep("slurm usr1", {0.364}, 1, 200000.0));
  const std::string job_id = submitted.at("job_ids").at(0);
  const std::string array_id = submit_array("--array=1-1");
  const std::string task = array_id + "_1";

  ASSERT_TRUE(poll_until([&] { return samples_stored(job_id) >= 20; }, 120.0)) << task_logs();
  // What --signal=B:USR1@SECONDS sends before the limit: SIGUSR1 to the batch shell.
  const auto signalled = shell("scancel -s USR1 -b '" + task + "'");
  ASSERT_EQ(signalled.status, 0) << signalled.output;
  ASSERT_TRUE(poll_until(
      [&] {
        for (const auto& type : cluster_->event_types(job_id)) {
          if (type == "lease_released") return true;
        }
        return false;
      },
      60.0))
      << task_logs();
  const json released = cluster_->job(job_id);
  ASSERT_TRUE(released.at("checkpoint").is_object()) << released.dump();
  EXPECT_EQ(released.at("checkpoint").at("samples_done"), released.at("samples_stored"));

  // The same array task, requeued by its script, resumes the job.
  ASSERT_TRUE(poll_until([&] { return cluster_->job(job_id).at("state") == "completed"; }, 300.0))
      << task_logs();
  const json finished = cluster_->job(job_id);
  const std::vector<std::string> first_then_requeued = {"slurm-" + array_id + "-1-r0",
                                                        "slurm-" + array_id + "-1-r1"};
  EXPECT_EQ(leasing_workers(job_id), first_then_requeued);
  EXPECT_EQ(task_field(task, "Restarts"), "1") << task_logs();
  EXPECT_NE(task_logs().find("resumed from checkpoint"), std::string::npos) << task_logs();
  expect_samples_stored_once(*cluster_, finished);
  expect_bit_identical_to_uninterrupted_run(*cluster_, job_id);
  EXPECT_TRUE(poll_until([&] { return squeue(array_id).empty(); }, kExitWhenIdleSeconds + 60.0))
      << task_logs();
}

TEST_F(Slurm, ATaskAtItsTimeLimitLosesNothingAcknowledgedAndTheNextTaskResumesBitExactly) {
  // Far longer than a one-minute limit: the job is still running when the limit comes.
  const json submitted = cluster_->submit(tiny_sweep("slurm time limit", {0.364}, 1, 1.0e6));
  const std::string job_id = submitted.at("job_ids").at(0);
  // SIGCONT in place of the USR1 warning, so the task meets its limit unwarned: SIGTERM,
  // then SIGKILL after KillWait.
  const std::string array_id = submit_array("--array=1-1 --time=1 --signal=B:CONT@1");
  const std::string task = array_id + "_1";

  std::vector<json> acknowledged;  // the samples the server answered for before the limit
  ASSERT_TRUE(poll_until(
      [&] {
        if (task_field(task, "JobState") == "TIMEOUT") return true;
        auto stored = cluster_->samples(job_id);
        if (stored.size() > acknowledged.size()) acknowledged = std::move(stored);
        return false;
      },
      240.0))
      << task_logs();
  ASSERT_FALSE(acknowledged.empty()) << task_logs();
  // Lease released after the SIGTERM's checkpoint, or expired after a SIGKILL.
  ASSERT_TRUE(poll_until([&] { return cluster_->job(job_id).at("state") == "queued"; }, 120.0))
      << task_logs();
  const auto after_limit = cluster_->samples(job_id);
  ASSERT_GE(after_limit.size(), acknowledged.size());
  for (std::size_t i = 0; i < acknowledged.size(); ++i) {
    ASSERT_EQ(after_limit[i], acknowledged[i]) << "acknowledged sample " << i << " changed";
  }
  const json cut = cluster_->job(job_id);
  ASSERT_TRUE(cut.at("checkpoint").is_object()) << cut.dump();
  const int resumed_from = cut.at("checkpoint").at("samples_done").get<int>();

  // A fresh array task resumes the job from the checkpoint; a stretch past that point
  // equals an uninterrupted run (samples do not depend on t_end: one trajectory).
  const std::string next_id = submit_array("--array=1-1");
  const std::size_t compared = static_cast<std::size_t>(resumed_from) + 30;
  ASSERT_TRUE(poll_until([&] { return cluster_->samples(job_id).size() >= compared; }, 240.0))
      << task_logs();
  shell("scancel '" + next_id + "'");
  EXPECT_NE(task_logs().find("resumed from checkpoint"), std::string::npos) << task_logs();
  json reference_spec = cut.at("spec");
  reference_spec["t_end"] = static_cast<double>(compared) * 10.0;  // sample_interval 10
  const auto reference = cluster_->reference_samples(reference_spec, job_id);
  const auto stored = cluster_->samples(job_id);
  ASSERT_EQ(reference.size(), compared);
  for (std::size_t i = 0; i < compared; ++i) {
    ASSERT_EQ(stored[i], reference[i]) << "sample " << i << " (resumed at " << resumed_from
                                       << ") differs from the uninterrupted run";
  }
}

}  // namespace
}  // namespace shearflow::testing

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new shearflow::testing::SlurmEnvironment);
  return RUN_ALL_TESTS();
}
