// shearflow-load: plays hundreds of workers against one real shearflow-server for a
// bounded time. Each simulated worker leases a job, heartbeats, uploads its samples in
// batches and completes it, then leases the next. The program checks that no job is
// leased to two workers at once and that every acknowledged sample is stored, and
// reports request latency (p50, p99, max) per route and the throughput.
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "child_process.hpp"
#include "json/spec_json.hpp"
#include "net/http_client.hpp"
#include "protocol/lease.hpp"
#include "protocol/paths.hpp"
#include "sample.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using shearflow::net::HttpClient;
using shearflow::net::HttpResponse;
using shearflow::net::HttpTransportError;

constexpr const char* kAdminToken = "load-admin-token";
constexpr const char* kWorkerToken = "load-worker-token";

struct Options {
  std::string server_binary;
  int workers = 200;
  double seconds = 20.0;
  int points = 0;  // grid points; jobs = points x seeds; 0: enough for the run (below)
  int seeds = 20;
  int samples_per_job = 20;
  int batch = 5;  // samples per upload
  double lease_seconds = 60.0;
};

[[noreturn]] void usage(const std::string& message) {
  std::fprintf(stderr,
               "shearflow-load: %s\n"
               "usage: shearflow-load [--workers N] [--seconds S] [--points P] [--seeds N]\n"
               "                      [--samples-per-job K] [--batch B] [--server-binary PATH]\n"
               "Starts shearflow-server on a free loopback port with a fresh database, submits\n"
               "P x N jobs of K samples, and runs N simulated workers for S seconds. Without\n"
               "--points, P is chosen so that the queue cannot run dry at 10000 requests/s.\n",
               message.c_str());
  std::exit(2);
}

// Grid points whose jobs outlast the run at 10,000 requests/s (twice the goal): a job
// takes 2 + 2 K/B requests, and a worker that finds the queue empty sleeps 200 ms per
// lease, which would measure the sleep rather than the server. At least 100 (main's
// default before: 2000 jobs, which 500 workers finish in about 4 s at 5000 requests/s).
int enough_points(const Options& options) {
  const double requests_per_job =
      2.0 + 2.0 * std::ceil(static_cast<double>(options.samples_per_job) / options.batch);
  const double jobs = 10000.0 * options.seconds / requests_per_job + options.workers;
  return std::max(100, static_cast<int>(std::ceil(jobs / options.seeds)));
}

Options parse(int argc, char** argv) {
  Options options;
  options.server_binary = (fs::path(argv[0]).parent_path() / "shearflow-server").string();
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") usage("help");
    if (i + 1 >= argc) usage(flag + " needs a value");
    const std::string value = argv[++i];
    try {
      if (flag == "--workers")
        options.workers = std::stoi(value);
      else if (flag == "--seconds")
        options.seconds = std::stod(value);
      else if (flag == "--points")
        options.points = std::stoi(value);
      else if (flag == "--seeds")
        options.seeds = std::stoi(value);
      else if (flag == "--samples-per-job")
        options.samples_per_job = std::stoi(value);
      else if (flag == "--batch")
        options.batch = std::stoi(value);
      else if (flag == "--server-binary")
        options.server_binary = value;
      else
        usage("unknown flag " + flag);
    } catch (const std::logic_error&) {
      usage(flag + " = '" + value + "' is not a number");
    }
  }
  if (options.points == 0) options.points = enough_points(options);
  if (options.workers < 1 || options.seconds <= 0 || options.points < 1 || options.seeds < 1 ||
      options.samples_per_job < 1 || options.batch < 1) {
    usage("every count must be positive");
  }
  return options;
}

// Latencies of one route, in milliseconds.
struct Latencies {
  std::vector<double> ms;
  std::uint64_t failures = 0;          // 5xx answers
  std::uint64_t transport_errors = 0;  // no answer (connection refused or reset, timeout)
};

double percentile(std::vector<double>& values, double fraction) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(fraction * static_cast<double>(values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k];
}

// What all simulated workers share: who holds which job, and what was acknowledged.
struct Ledger {
  std::mutex mutex;
  std::map<std::string, int> holder;                  // job -> worker, while leased
  std::map<std::string, std::uint64_t> acknowledged;  // job -> samples acknowledged
  std::uint64_t double_leases = 0;
  std::uint64_t unexpected = 0;  // 4xx answers that should not happen
  std::string first_unexpected;
  std::string first_server_error;
  std::string first_transport_error;
};

// CPU seconds (user + system) that process `pid` has used so far, from /proc; -1 if
// unreadable.
double process_cpu_seconds(pid_t pid) {
  std::FILE* file = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (!file) return -1.0;
  char text[2048] = {};
  const std::size_t length = std::fread(text, 1, sizeof(text) - 1, file);
  std::fclose(file);
  // Fields after the command name (which may hold spaces) in parentheses: state is the
  // 3rd field, utime and stime the 14th and 15th.
  const char* after_name = std::strrchr(text, ')');
  if (!after_name || length == 0) return -1.0;
  unsigned long long utime = 0, stime = 0;
  if (std::sscanf(after_name + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu", &utime,
                  &stime) != 2) {
    return -1.0;
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// CPU seconds this process has used so far.
double own_cpu_seconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// The sample a simulated worker uploads as index `index` of a job of `spec` (the same
// for every job of the load sweep, whose jobs differ only in u and seed).
json made_up_sample(const shearflow::ExperimentSpec& spec, std::uint64_t index) {
  shearflow::Sample sample;
  sample.index = index;
  sample.step = (index + 1) * spec.steps_per_sample();
  sample.time = static_cast<double>(sample.step) * spec.dt;
  const int bins = spec.bin_count();
  sample.bin_height = spec.L_y / bins;
  for (int bin = 0; bin < bins; ++bin) {
    sample.v_x.push_back(0.01 * bin + 1e-3 * static_cast<double>(index));
    sample.v_y.push_back(0.0);
    sample.dvy2.push_back(1e-4);
    sample.phi.push_back(0.85);
  }
  return shearflow::sample_to_json(sample);
}

class SimulatedWorker {
 public:
  SimulatedWorker(int id, const std::string& url, const Options& options, Ledger& ledger,
                  Clock::time_point deadline)
      : id_(id),
        client_(url, kWorkerToken),
        options_(options),
        ledger_(ledger),
        deadline_(deadline) {
    client_.set_timeouts(5.0, 30.0);
  }

  void run() {
    while (Clock::now() < deadline_) {
      const auto reply = timed("lease", [&] {
        return client_.post_json(shearflow::protocol::kLeasesPath,
                                 json{{"worker", "load:" + std::to_string(id_)}}.dump());
      });
      if (!reply) continue;
      if (reply->status == 204) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        continue;
      }
      if (reply->status != 200) {
        unexpected("lease", *reply);
        continue;
      }
      const shearflow::protocol::Lease lease =
          shearflow::protocol::lease_from_json(json::parse(reply->body));
      work_on(lease.job_id, static_cast<std::uint64_t>(lease.attempt),
              shearflow::spec_from_json(lease.spec), lease.samples_stored);
    }
  }

  std::map<std::string, Latencies> latencies;
  std::uint64_t requests = 0;

 private:
  template <typename Request>
  std::optional<HttpResponse> timed(const std::string& route, Request&& request) {
    const auto start = Clock::now();
    try {
      HttpResponse response = request();
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      ++requests;
      latencies[route].ms.push_back(ms);
      if (response.status >= 500) {
        ++latencies[route].failures;
        std::lock_guard lock(ledger_.mutex);
        if (ledger_.first_server_error.empty()) {
          ledger_.first_server_error =
              route + ": " + std::to_string(response.status) + " " + response.body.substr(0, 300);
        }
        return std::nullopt;
      }
      return response;
    } catch (const HttpTransportError& error) {
      ++latencies[route].transport_errors;
      {
        std::lock_guard lock(ledger_.mutex);
        if (ledger_.first_transport_error.empty()) ledger_.first_transport_error = error.what();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      return std::nullopt;
    }
  }

  void unexpected(const std::string& what, const HttpResponse& response) {
    std::lock_guard lock(ledger_.mutex);
    if (ledger_.unexpected++ == 0) {
      ledger_.first_unexpected =
          what + ": " + std::to_string(response.status) + " " + response.body.substr(0, 300);
    }
  }

  void work_on(const std::string& job_id, std::uint64_t attempt,
               const shearflow::ExperimentSpec& spec, std::uint64_t stored) {
    {
      std::lock_guard lock(ledger_.mutex);
      if (!ledger_.holder.emplace(job_id, id_).second) ++ledger_.double_leases;
    }
    using shearflow::protocol::job_path;
    const std::uint64_t expected = spec.total_steps() / spec.steps_per_sample();
    std::uint64_t next = stored;
    bool released = false;
    while (next < expected) {
      if (Clock::now() >= deadline_) {  // out of time: hand the job back
        {
          // Before the release: another worker may lease the job the moment it is back.
          std::lock_guard lock(ledger_.mutex);
          ledger_.holder.erase(job_id);
        }
        timed("release", [&] {
          return client_.post_json(job_path(job_id, "release"), json{{"attempt", attempt}}.dump());
        });
        released = true;
        break;
      }
      const std::uint64_t step = next * spec.steps_per_sample();
      timed("heartbeat", [&] {
        return client_.post_json(
            job_path(job_id, "heartbeat"),
            json{{"attempt", attempt}, {"step", step}, {"time", step * spec.dt}}.dump());
      });
      const std::uint64_t end = std::min<std::uint64_t>(expected, next + options_.batch);
      const std::string body = "{\"attempt\":" + std::to_string(attempt) +
                               ",\"samples\":" + samples_text(spec, next, end) + "}";
      const auto reply =
          timed("samples", [&] { return client_.post_json(job_path(job_id, "samples"), body); });
      if (!reply) continue;  // retried: the upload is idempotent
      if (reply->status != 200) {
        unexpected("samples", *reply);
        break;
      }
      next = end;
      std::lock_guard lock(ledger_.mutex);
      ledger_.acknowledged[job_id] = next;
    }
    if (!released && next >= expected) {
      for (int tries = 0; tries < 5; ++tries) {
        const auto reply = timed("complete", [&] {
          return client_.post_json(job_path(job_id, "complete"), json{{"attempt", attempt}}.dump());
        });
        if (!reply) continue;
        if (reply->status != 200) unexpected("complete", *reply);
        break;
      }
    }
    if (released) return;
    std::lock_guard lock(ledger_.mutex);
    ledger_.holder.erase(job_id);
  }

  // The JSON array of samples [from, to) of a job of `spec`, made once per batch and
  // kept: building it anew for each upload took a third of the load generator's CPU,
  // which shares the two cores with the server it measures.
  const std::string& samples_text(const shearflow::ExperimentSpec& spec, std::uint64_t from,
                                  std::uint64_t to) {
    const BatchKey key{spec.bin_count(), spec.steps_per_sample(), spec.dt, spec.L_y, from, to};
    auto found = batch_texts_.find(key);
    if (found != batch_texts_.end()) return found->second;
    json samples = json::array();
    for (std::uint64_t index = from; index < to; ++index)
      samples.push_back(made_up_sample(spec, index));
    return batch_texts_.emplace(key, samples.dump()).first->second;
  }

  int id_;
  HttpClient client_;
  // What a batch's samples depend on: bins, sampling, and the indices.
  using BatchKey = std::tuple<int, std::uint64_t, double, double, std::uint64_t, std::uint64_t>;
  std::map<BatchKey, std::string> batch_texts_;
  const Options& options_;
  Ledger& ledger_;
  Clock::time_point deadline_;
};

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  char directory_template[] = "/tmp/shearflow-load-XXXXXX";
  const char* directory = ::mkdtemp(directory_template);
  if (!directory) usage("cannot create a temporary directory");
  const fs::path work = directory;
  const int port = shearflow::testing::free_loopback_port();
  const std::string url = "http://127.0.0.1:" + std::to_string(port);
  shearflow::testing::ChildProcess server(
      {options.server_binary, "--db", (work / "load.db").string(), "--listen",
       "127.0.0.1:" + std::to_string(port), "--lease-seconds",
       std::to_string(options.lease_seconds)},
      {{"SHEARFLOW_ADMIN_TOKEN", kAdminToken}, {"SHEARFLOW_WORKER_TOKEN", kWorkerToken}},
      work / "server.log");
  HttpClient admin(url, kAdminToken);
  admin.set_timeouts(1.0, 120.0);
  bool healthy = false;
  for (int i = 0; i < 200 && !healthy; ++i) {
    try {
      healthy = admin.get("/healthz").status == 200;
    } catch (const HttpTransportError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  if (!healthy) {
    std::fprintf(stderr, "shearflow-load: the server did not start: %s\n", server.log().c_str());
    return 1;
  }

  json grid_u = json::array();
  // u in (0, 0.1]: with the former 100 points, 0.001 to 0.1 as before.
  for (int p = 0; p < options.points; ++p) grid_u.push_back(0.1 * (p + 1) / options.points);
  const json sweep = {{"name", "load"},
                      {"base",
                       {{"phi", 0.9},
                        {"L_y", 12.0},
                        {"aspect", 1.0},
                        {"t_end", 1.0 * options.samples_per_job},
                        {"sample_interval", 1.0}}},
                      {"grid", {{"u", grid_u}}},
                      {"seeds", options.seeds}};
  const auto submitted = admin.post_json("/api/v1/sweeps", sweep.dump());
  if (submitted.status != 201) {
    std::fprintf(stderr, "shearflow-load: submit failed: %d %s\n", submitted.status,
                 submitted.body.c_str());
    return 1;
  }
  const std::size_t jobs = json::parse(submitted.body).at("jobs").get<std::size_t>();

  Ledger ledger;
  const double server_cpu_before = process_cpu_seconds(server.pid());
  const double own_cpu_before = own_cpu_seconds();
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(options.seconds));
  std::vector<std::unique_ptr<SimulatedWorker>> workers;
  for (int i = 0; i < options.workers; ++i) {
    workers.push_back(std::make_unique<SimulatedWorker>(i, url, options, ledger, deadline));
  }
  std::vector<std::thread> threads;
  for (auto& worker : workers) threads.emplace_back([&worker] { worker->run(); });
  for (auto& thread : threads) thread.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  const double server_cpu = process_cpu_seconds(server.pid()) - server_cpu_before;
  const double own_cpu = own_cpu_seconds() - own_cpu_before;

  // Every acknowledged sample is stored: the server's count per job equals ours.
  std::uint64_t acknowledged = 0, lost = 0, jobs_touched = 0;
  for (const auto& [job_id, count] : ledger.acknowledged) {
    acknowledged += count;
    ++jobs_touched;
    const auto reply = admin.get(shearflow::protocol::job_record_path(job_id));
    const std::uint64_t stored =
        reply.status == 200 ? json::parse(reply.body).at("samples_stored").get<std::uint64_t>() : 0;
    if (stored < count) lost += count - stored;
  }
  const json status = json::parse(admin.get("/api/v1/status").body);
  const std::uint64_t completed = status.at("jobs_by_state").at("completed").get<std::uint64_t>();

  std::map<std::string, Latencies> merged;
  std::uint64_t requests = 0;
  for (auto& worker : workers) {
    requests += worker->requests;
    for (auto& [route, latency] : worker->latencies) {
      auto& into = merged[route];
      into.ms.insert(into.ms.end(), latency.ms.begin(), latency.ms.end());
      into.failures += latency.failures;
      into.transport_errors += latency.transport_errors;
    }
  }
  std::printf("shearflow-load: %d workers, %.1f s, %zu jobs of %d samples (batches of %d)\n",
              options.workers, elapsed, jobs, options.samples_per_job, options.batch);
  std::printf("%-10s %9s %9s %9s %9s %9s %9s\n", "route", "answered", "p50 ms", "p99 ms", "max ms",
              "5xx", "no answer");
  std::vector<double> all;
  for (auto& [route, latency] : merged) {
    all.insert(all.end(), latency.ms.begin(), latency.ms.end());
    const double max =
        latency.ms.empty() ? 0.0 : *std::max_element(latency.ms.begin(), latency.ms.end());
    std::printf("%-10s %9zu %9.2f %9.2f %9.2f %9llu %9llu\n", route.c_str(), latency.ms.size(),
                percentile(latency.ms, 0.5), percentile(latency.ms, 0.99), max,
                static_cast<unsigned long long>(latency.failures),
                static_cast<unsigned long long>(latency.transport_errors));
  }
  std::printf("%-10s %9zu %9.2f %9.2f\n", "all", all.size(), percentile(all, 0.5),
              percentile(all, 0.99));
  std::printf("throughput: %.0f requests/s, %.0f samples/s acknowledged, %llu jobs completed\n",
              static_cast<double>(requests) / elapsed, static_cast<double>(acknowledged) / elapsed,
              static_cast<unsigned long long>(completed));
  // CPU per request: what the throughput would be on cores of our own, as the machine
  // is shared (docs/RELIABILITY.md).
  std::printf(
      "cpu during the run: server %.1f s, load generator %.1f s; %.0f us per request (server "
      "%.0f us)\n",
      server_cpu, own_cpu, 1e6 * (server_cpu + own_cpu) / static_cast<double>(requests),
      1e6 * server_cpu / static_cast<double>(requests));
  std::printf(
      "checks: jobs leased twice at once = %llu, acknowledged samples lost = %llu of %llu "
      "(%llu jobs), unexpected 4xx = %llu\n",
      static_cast<unsigned long long>(ledger.double_leases), static_cast<unsigned long long>(lost),
      static_cast<unsigned long long>(acknowledged), static_cast<unsigned long long>(jobs_touched),
      static_cast<unsigned long long>(ledger.unexpected));
  if (!ledger.first_unexpected.empty())
    std::printf("first unexpected answer: %s\n", ledger.first_unexpected.c_str());
  if (!ledger.first_server_error.empty())
    std::printf("first 5xx: %s\n", ledger.first_server_error.c_str());
  if (!ledger.first_transport_error.empty()) {
    std::printf("first request without an answer (retried): %s\n",
                ledger.first_transport_error.c_str());
  }
  server.signal(SIGTERM);
  server.wait(30.0);
  const bool ok = ledger.double_leases == 0 && lost == 0 && ledger.unexpected == 0;
  if (ok)
    fs::remove_all(work);
  else
    std::printf("kept %s for inspection\n", work.c_str());
  return ok ? 0 : 1;
}
