// Faults with real processes, each many times where chance decides what is hit: workers
// SIGKILLed at random points, the server SIGKILLed during uploads, the server down for a
// while, a zombie worker, the disk under the database full. In every case nothing that
// was acknowledged is lost, nothing is stored twice, and the results equal an
// uninterrupted run bit for bit. Figures for docs/RELIABILITY.md are printed as
// "[ figure   ] name = value".
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include "fault_support.hpp"
#include "simulation.hpp"

namespace shearflow::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::size_t spool_entries(const fs::path& spool) {
  if (!fs::exists(spool)) return 0;
  std::size_t entries = 0;
  for (const auto& item : fs::recursive_directory_iterator(spool)) {
    if (item.is_regular_file() &&
        item.path().filename().string().find("lock") == std::string::npos) {
      ++entries;
    }
  }
  return entries;
}

// Chance, but the same chance every run: a failure can be replayed.
std::mt19937& chance() {
  static std::mt19937 generator(20261214);
  return generator;
}

double uniform(double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(chance());
}

TEST(Fault, SlowWorkersKilledAtRandomPointsManyTimesStillFinishBitExactly) {
  Cluster cluster(current_test_name());
  // Short leases so a killed worker's job is soon free; attempts without limit here,
  // since every kill costs one.
  cluster.start_server({"--lease-seconds", "1", "--max-attempts", "1000"});
  const json submitted = cluster.submit(tiny_sweep("random kills", {0.364, 0.727}, 1, 40000.0));
  const std::vector<std::string> worker_flags =
      joined({"--checkpoint-interval", "0.3"}, kFastUploads);

  constexpr int kKills = 16;
  int kills = 0;
  int generation = 0;
  // Two worker slots; each kill hits one at a random moment of its life (preparing,
  // stepping, uploading, checkpointing), and a fresh worker takes the slot and the
  // dead one's spool directory.
  std::vector<ChildProcess*> slots;
  for (int slot = 0; slot < 2; ++slot) {
    slots.push_back(&cluster.start_worker("slot" + std::to_string(slot), worker_flags));
  }
  while (kills < kKills && !all_jobs_completed(cluster)) {
    sleep_seconds(uniform(0.2, 2.5));
    const int slot = std::uniform_int_distribution<int>(0, 1)(chance());
    slots[slot]->signal(SIGKILL);
    ASSERT_EQ(slots[slot]->wait(10.0), 128 + SIGKILL);
    ++kills;
    slots[slot] = &cluster.start_worker("slot" + std::to_string(slot), worker_flags);
    ++generation;
  }
  ASSERT_TRUE(wait_until([&] { return all_jobs_completed(cluster); }, 240.0))
      << cluster.log_tail(*slots[0]) << cluster.log_tail(*slots[1]);
  report("worker_kills", kills);
  EXPECT_GE(kills, kKills / 2) << "the jobs finished too soon to be hit often; make them longer";

  std::int64_t attempts = 0;
  for (const json& job : cluster.jobs()) {
    attempts += job.at("attempt").get<std::int64_t>();
    expect_samples_stored_once(cluster, job);
  }
  report("worker_kill_attempts", attempts);
  for (const json& id : submitted.at("job_ids")) {
    expect_bit_identical_to_uninterrupted_run(cluster, id.get<std::string>());
  }
}

// Leases one job for the test itself and uploads made-up samples in batches as fast as
// the server takes them, retrying a batch until it is acknowledged: the test then knows
// exactly which uploads the server acknowledged before each kill.
class AcknowledgedUploader {
 public:
  AcknowledgedUploader(const Cluster& cluster, const std::string& job_id, std::uint64_t attempt,
                       const ExperimentSpec& spec)
      : client_(cluster.worker_client()), job_id_(job_id), attempt_(attempt), spec_(spec) {
    client_.set_timeouts(0.3, 2.0);
    thread_ = std::thread([this] { run(); });
  }
  ~AcknowledgedUploader() { stop(); }
  void stop() {
    stopping_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t acknowledged() const { return acknowledged_; }
  std::uint64_t refused() const { return refused_; }
  std::uint64_t transport_errors() const { return transport_errors_; }

 private:
  void run() {
    const std::string path = "/api/v1/jobs/" + job_id_;
    auto last_heartbeat = std::chrono::steady_clock::now();
    while (!stopping_) {
      const std::uint64_t first = acknowledged_;
      json samples = json::array();
      for (std::uint64_t index = first; index < first + 4; ++index) {
        samples.push_back(made_up_sample(spec_, index));
      }
      try {
        const auto response = client_.post_json(
            path + "/samples", json{{"attempt", attempt_}, {"samples", samples}}.dump());
        if (response.status == 200) {
          acknowledged_ = first + 4;
        } else if (response.status < 500) {
          ++refused_;  // must never happen: the test fails on it
        }
        if (std::chrono::steady_clock::now() - last_heartbeat > std::chrono::seconds(2)) {
          client_.post_json(path + "/heartbeat",
                            json{{"attempt", attempt_}, {"step", 0}, {"time", 0.0}}.dump());
          last_heartbeat = std::chrono::steady_clock::now();
        }
      } catch (const net::HttpTransportError&) {
        ++transport_errors_;
        sleep_seconds(0.02);
      }
    }
  }

  net::HttpClient client_;
  std::string job_id_;
  std::uint64_t attempt_;
  ExperimentSpec spec_;
  std::atomic<bool> stopping_{false};
  std::atomic<std::uint64_t> acknowledged_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> transport_errors_{0};
  std::thread thread_;
};

TEST(Fault, SlowServerKilledDuringUploadsManyTimesLosesNothingAcknowledged) {
  Cluster cluster(current_test_name());
  cluster.start_server({"--lease-seconds", "60"});
  // The test's own job first, leased before any worker starts: long enough never to end.
  const std::string probe_id =
      cluster.submit(tiny_sweep("probe", {0.1}, 1, 1.0e6)).at("job_ids").at(0);
  auto lease_reply = cluster.worker_client().post_json("/api/v1/leases", R"({"worker":"probe"})");
  ASSERT_EQ(lease_reply.status, 200) << lease_reply.body;
  const json lease = json::parse(lease_reply.body);
  ASSERT_EQ(lease.at("job_id"), probe_id);
  AcknowledgedUploader uploader(cluster, probe_id, lease.at("attempt"),
                                spec_from_json(lease.at("spec")));

  const json submitted = cluster.submit(tiny_sweep("server kills", {0.364, 0.727}, 1, 30000.0));
  const auto worker_flags = joined({"--checkpoint-interval", "0.5"}, kFastUploads);
  ChildProcess& a = cluster.start_worker("a", joined({"--once"}, worker_flags));
  ChildProcess& b = cluster.start_worker("b", joined({"--once"}, worker_flags));

  constexpr int kKills = 12;
  std::uint64_t acknowledged_before_last_kill = 0;
  for (int kill = 0; kill < kKills; ++kill) {
    sleep_seconds(uniform(0.3, 1.5));
    const std::uint64_t acknowledged = uploader.acknowledged();  // read before the kill
    cluster.server().signal(SIGKILL);
    ASSERT_EQ(cluster.server().wait(10.0), 128 + SIGKILL);
    {
      SCOPED_TRACE("after kill " + std::to_string(kill + 1));
      expect_database_consistent(cluster.db());
      const std::string stored = sqlite_query(
          cluster.db(), "SELECT COUNT(*) FROM samples WHERE job_id = '" + probe_id + "'");
      EXPECT_GE(std::stoull(stored), acknowledged) << "an acknowledged upload was lost";
    }
    acknowledged_before_last_kill = acknowledged;
    sleep_seconds(uniform(0.0, 1.0));  // down for a moment: the workers spool
    cluster.start_server({"--lease-seconds", "60"});
  }
  report("server_kills", kKills);

  EXPECT_EQ(a.wait(180.0), 0) << cluster.log_tail(a);
  EXPECT_EQ(b.wait(180.0), 0) << cluster.log_tail(b);
  uploader.stop();
  report("probe_batches_acknowledged", static_cast<long long>(uploader.acknowledged() / 4));
  report("probe_transport_errors", static_cast<long long>(uploader.transport_errors()));
  EXPECT_EQ(uploader.refused(), 0u) << "an upload was refused with a 4xx";
  EXPECT_GT(acknowledged_before_last_kill, 0u);

  // Every acknowledged sample is there, once, in order.
  const auto probe_samples = cluster.samples(probe_id);
  ASSERT_EQ(probe_samples.size(), uploader.acknowledged());
  for (std::size_t i = 0; i < probe_samples.size(); ++i) {
    ASSERT_EQ(probe_samples[i].at("index").get<std::size_t>(), i);
  }
  for (const json& id : submitted.at("job_ids")) {
    const json job = cluster.job(id.get<std::string>());
    EXPECT_EQ(job.at("state"), "completed");
    EXPECT_EQ(job.at("attempt"), 1) << "the workers kept their leases across the restarts";
    expect_samples_stored_once(cluster, job);
  }
  expect_bit_identical_to_uninterrupted_run(cluster, submitted.at("job_ids").at(1));
  cluster.server().signal(SIGKILL);
  cluster.server().wait(10.0);
  expect_database_consistent(cluster.db());
}

TEST(Fault, SlowServerDownForAWhileWorkersSpoolRetryAndCatchUpWithoutDuplicates) {
  Cluster cluster(current_test_name());
  cluster.start_server({"--lease-seconds", "30"});
  const json submitted = cluster.submit(tiny_sweep("server down", {0.364, 0.727}, 1, 10000.0));
  const auto worker_flags = joined({"--once", "--checkpoint-interval", "0.5"}, kFastUploads);
  ChildProcess& a = cluster.start_worker("a", worker_flags);
  ChildProcess& b = cluster.start_worker("b", worker_flags);
  ASSERT_TRUE(wait_until(
      [&] {
        const auto jobs = cluster.jobs();
        return std::all_of(jobs.begin(), jobs.end(), [](const json& job) {
          return job.at("state") == "running" && job.at("samples_stored").get<int>() >= 5;
        });
      },
      60.0))
      << cluster.log_tail(a) << cluster.log_tail(b);

  // A clean stop this time (an operator's restart); down longer than the backoff's
  // first steps, shorter than the lease.
  cluster.server().signal(SIGTERM);
  ASSERT_EQ(cluster.server().wait(15.0), 0) << cluster.log_tail(cluster.server());
  sleep_seconds(8.0);
  const std::size_t spooled =
      spool_entries(cluster.spool_of("a")) + spool_entries(cluster.spool_of("b"));
  EXPECT_GT(spooled, 4u) << "the workers should keep their uploads while the server is down";
  report("uploads_spooled_while_down", static_cast<long long>(spooled));
  cluster.start_server({"--lease-seconds", "30"});

  EXPECT_EQ(a.wait(180.0), 0) << cluster.log_tail(a);
  EXPECT_EQ(b.wait(180.0), 0) << cluster.log_tail(b);
  for (const json& job : cluster.jobs()) {
    EXPECT_EQ(job.at("state"), "completed");
    EXPECT_EQ(job.at("attempt"), 1);
    expect_samples_stored_once(cluster, job);
  }
  for (const char* name : {"a", "b"}) {
    EXPECT_EQ(spool_entries(cluster.spool_of(name)), 0u) << "spool of " << name;
  }
  const std::string logs = a.log() + b.log();
  EXPECT_NE(logs.find("unreachable"), std::string::npos) << logs.substr(0, 2000);
  EXPECT_NE(logs.find("reachable again"), std::string::npos) << logs.substr(0, 2000);
  for (const json& id : submitted.at("job_ids")) {
    expect_bit_identical_to_uninterrupted_run(cluster, id.get<std::string>());
  }
}

TEST(Fault, AZombieWorkerThatKeepsUploadingIsRefusedAndTheHeirsResultsStand) {
  Cluster cluster(current_test_name());
  cluster.start_server({"--lease-seconds", "3"});  // the heir must keep its lease
  const std::string job_id =
      cluster.submit(tiny_sweep("zombie", {0.364}, 1, 2000.0)).at("job_ids").at(0);
  auto zombie = cluster.worker_client();
  const auto lease_reply = zombie.post_json("/api/v1/leases", R"({"worker":"zombie"})");
  ASSERT_EQ(lease_reply.status, 200) << lease_reply.body;
  const json lease = json::parse(lease_reply.body);
  ASSERT_EQ(lease.at("attempt"), 1);
  const ExperimentSpec spec = spec_from_json(lease.at("spec"));
  const std::string path = "/api/v1/jobs/" + job_id;

  // The zombie's honest beginning: three real samples and a checkpoint, then silence.
  Simulation simulation(spec);
  json honest = json::array();
  simulation.advance(3 * spec.steps_per_sample(),
                     [&](const Sample& sample) { honest.push_back(sample_to_json(sample)); });
  ASSERT_EQ(
      zombie.post_json(path + "/samples", json{{"attempt", 1}, {"samples", honest}}.dump()).status,
      200);
  const auto checkpoint = simulation.checkpoint();
  ASSERT_EQ(zombie.put_binary(path + "/checkpoint?attempt=1", checkpoint).status, 200);
  ASSERT_TRUE(wait_until([&] { return cluster.job(job_id).at("state") == "queued"; }, 15.0));

  ChildProcess& heir = cluster.start_worker("heir", joined({"--once"}, kFastUploads));
  ASSERT_TRUE(wait_until([&] { return cluster.job(job_id).at("attempt") == 2; }, 15.0));
  // The zombie wakes up and carries on under attempt 1 with made-up results, while the
  // heir computes the real ones.
  std::map<int, int> answers;
  int writes = 0;
  std::uint64_t next = 3;
  // At least five rounds even when the heir is quick: after its completion the zombie's
  // writes must still be refused.
  while (heir.running() || writes < 30) {
    const json fake =
        json::array({made_up_sample(spec, next, 99.0), made_up_sample(spec, next + 1, 99.0)});
    ++answers[zombie.post_json(path + "/samples", json{{"attempt", 1}, {"samples", fake}}.dump())
                  .status];
    ++answers[zombie.put_binary(path + "/checkpoint?attempt=1", checkpoint).status];
    ++answers[zombie
                  .post_json(path + "/heartbeat",
                             json{{"attempt", 1}, {"step", 10}, {"time", 0.1}}.dump())
                  .status];
    ++answers[zombie.post_json(path + "/complete", json{{"attempt", 1}}.dump()).status];
    ++answers[zombie.post_json(path + "/fail", json{{"attempt", 1}, {"reason", "zombie"}}.dump())
                  .status];
    ++answers[zombie.post_json(path + "/release", json{{"attempt", 1}}.dump()).status];
    writes += 6;
    next = cluster.job(job_id).at("samples_stored").get<std::uint64_t>();
    sleep_seconds(0.05);
  }
  ASSERT_EQ(heir.wait(1.0), 0) << cluster.log_tail(heir);
  report("zombie_writes", writes);
  EXPECT_EQ(answers[409], writes) << "every write of the zombie must be refused with 409";
  EXPECT_GE(writes, 30);

  const json job = cluster.job(job_id);
  EXPECT_EQ(job.at("state"), "completed");
  EXPECT_EQ(job.at("attempt"), 2);
  EXPECT_EQ(job.at("failed_attempts"), 0)
      << "the expired attempt stored samples and a checkpoint: progress, not a failure";
  // After the expiry, no event carries attempt 1.
  bool expired = false;
  const json events = cluster.get(path + "/events");
  for (const json& event : events.at("events")) {
    if (expired) {
      EXPECT_NE(event.at("attempt"), 1) << event.dump();
    }
    if (event.at("type") == "lease_expired") expired = true;
  }
  EXPECT_TRUE(expired);
  expect_samples_stored_once(cluster, job);
  expect_bit_identical_to_uninterrupted_run(cluster, job_id);
}

// A small filesystem of its own for the database, unmounted at the end.
class SmallFilesystem {
 public:
  SmallFilesystem(const fs::path& directory, const std::string& size) : directory_(directory) {
    fs::create_directories(directory_);
    const std::string options = "size=" + size;
    if (::mount("tmpfs", directory_.c_str(), "tmpfs", 0, options.c_str()) != 0) {
      error_ = std::strerror(errno);
    } else {
      mounted_ = true;
    }
  }
  ~SmallFilesystem() {
    if (mounted_) ::umount2(directory_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }

  // Writes `file` until the filesystem refuses more; returns the bytes written.
  static std::size_t fill(const fs::path& file) {
    FILE* out = std::fopen(file.c_str(), "wb");
    if (!out) return 0;
    std::vector<char> block(64 * 1024, 'f');
    std::size_t written = 0;
    for (std::size_t n; (n = std::fwrite(block.data(), 1, block.size(), out)) > 0;) {
      written += n;
      if (n < block.size() || std::fflush(out) != 0) break;
    }
    std::fclose(out);
    return written;
  }

 private:
  fs::path directory_;
  bool mounted_ = false;
  std::string error_;
};

TEST(Fault, TheDiskFullUnderTheDatabaseIs503KeepsWhatItHadAndRecovers) {
  Cluster cluster(current_test_name());
  SmallFilesystem disk(cluster.work() / "disk", "32m");  // the job's 1000 samples need ~10 MB
  if (!disk.mounted()) {
    GTEST_SKIP() << "cannot mount a size-limited tmpfs for the database (" << disk.error()
                 << "; needs root or CAP_SYS_ADMIN): the disk-full test is skipped";
  }
  const fs::path db = cluster.work() / "disk" / "shearflow.db";
  cluster.start_server({"--db", db.string(), "--lease-seconds", "30"});
  const std::string job_id =
      cluster.submit(tiny_sweep("disk full", {0.364}, 1, 10000.0)).at("job_ids").at(0);
  ChildProcess& worker =
      cluster.start_worker("w", joined({"--once", "--checkpoint-interval", "0.5"}, kFastUploads));
  ASSERT_TRUE(
      wait_until([&] { return cluster.job(job_id).at("samples_stored").get<int>() >= 5; }, 60.0))
      << cluster.log_tail(worker);

  const fs::path filler = cluster.work() / "disk" / "filler";
  const std::size_t filled = SmallFilesystem::fill(filler);
  ASSERT_GT(filled, 0u);
  // Writes now fail: a new sweep gets 503 (perhaps only once SQLite needs a new page).
  int status = 0;
  std::string body;
  int submissions = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        const auto reply = cluster.admin().post_json(
            "/api/v1/sweeps",
            tiny_sweep("while full " + std::to_string(submissions++), {0.1}, 1, 10.0).dump());
        status = reply.status;
        body = reply.body;
        return status == 503;
      },
      30.0))
      << "last answer " << status << " " << body;
  EXPECT_NE(body.find("storage_full"), std::string::npos) << body;
  const json while_full = cluster.job(job_id);  // reads still work
  const auto samples_while_full = cluster.samples(job_id);
  sleep_seconds(3.0);
  EXPECT_TRUE(cluster.server().running()) << cluster.log_tail(cluster.server());
  EXPECT_EQ(cluster.job(job_id).at("samples_stored"), while_full.at("samples_stored"))
      << "nothing was stored while the disk was full";
  const auto metrics = cluster.anonymous().get("/metrics");
  EXPECT_NE(metrics.body.find("code=\"503\""), std::string::npos) << metrics.body;
  report("disk_full_submissions_until_503", submissions);

  fs::remove(filler);  // space returns
  EXPECT_EQ(worker.wait(180.0), 0) << cluster.log_tail(worker);
  const json job = cluster.job(job_id);
  EXPECT_EQ(job.at("state"), "completed");
  const auto samples = cluster.samples(job_id);
  ASSERT_GE(samples.size(), samples_while_full.size());
  for (std::size_t i = 0; i < samples_while_full.size(); ++i) {
    ASSERT_EQ(samples[i], samples_while_full[i]) << "sample " << i << " changed";
  }
  expect_samples_stored_once(cluster, job);
  expect_bit_identical_to_uninterrupted_run(cluster, job_id);
  cluster.server().signal(SIGTERM);
  ASSERT_EQ(cluster.server().wait(15.0), 0);
  expect_database_consistent(db);
}

}  // namespace
}  // namespace shearflow::testing
