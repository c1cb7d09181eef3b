#include "worker.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "job_runner.hpp"
#include "spool.hpp"
#include "stop_signal.hpp"

namespace shearflow::worker {

std::string default_worker_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown");
  return std::string(host) + ":" + std::to_string(::getpid());
}

Worker::Worker(WorkerOptions options)
    : options_(std::move(options)),
      api_(HttpClient(options_.server_url, options_.token, options_.ca_cert_file),
           options_.worker_name.empty() ? default_worker_name() : options_.worker_name),
      progress_(stderr, options_.progress_interval) {}

void Worker::nap(double seconds) const {
  const auto until =
      Backoff::Clock::now() + std::chrono::duration_cast<Backoff::Clock::duration>(
                                  std::chrono::duration<double>(std::max(0.0, seconds)));
  while (!stop_requested() && Backoff::Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void Worker::deliver_leftovers() {
  for (const auto& directory : JobSpool::list(options_.spool_directory)) {
    auto spool = JobSpool::adopt(directory);
    if (!spool) continue;
    std::string refusal;
    const DrainResult result = drain_spool(api_, *spool, backoff_, refusal);
    if (result == DrainResult::Pending) return;  // the server is away; try again later
    progress_.note("leftover spool " + directory.filename().string() +
                   (result == DrainResult::Empty ? ": delivered" : ": dropped (" + refusal + ")"));
    spool->remove_all();
  }
}

int Worker::run() {
  progress_.note(api_.worker_name() + " pulling jobs from " + api_.base_url());
  bool reported_unreachable = false;
  bool left_undelivered = false;
  // When a job was last leased or finished: the start of the current idle spell.
  auto busy_until = Backoff::Clock::now();
  try {
    deliver_leftovers();
    while (!stop_requested()) {
      if (!backoff_.ready()) {
        nap(backoff_.seconds_until_ready());
        continue;
      }
      std::optional<Lease> lease;
      try {
        lease = api_.lease();
        backoff_.success();
        if (reported_unreachable) progress_.note("server reachable again");
        reported_unreachable = false;
      } catch (const HttpTransportError& error) {
        backoff_.failure();
        if (!reported_unreachable) {
          progress_.note(std::string("server unreachable (") + error.what() + "); retrying");
          reported_unreachable = true;
        }
        continue;
      } catch (const ServerError& error) {
        if (error.status() == 401 || error.status() == 403) throw;
        progress_.note(error.what());
        backoff_.failure();
        continue;
      }
      if (!lease) {
        if (options_.once) {
          progress_.note("no job queued");
          break;
        }
        const double idle_seconds =
            std::chrono::duration<double>(Backoff::Clock::now() - busy_until).count();
        if (options_.exit_when_idle > 0.0 && idle_seconds >= options_.exit_when_idle) {
          progress_.note("no job leased for " + std::to_string(static_cast<long>(idle_seconds)) +
                         " s; leaving (--exit-when-idle)");
          break;
        }
        nap(options_.idle_poll_interval);
        continue;
      }
      progress_.note("leased job " + lease->job_id + " (attempt " + std::to_string(lease->attempt) +
                     ")");
      JobRunner runner(api_, options_, *lease, backoff_, progress_);
      const JobOutcome outcome = runner.run();
      left_undelivered = outcome == JobOutcome::Undelivered;
      busy_until = Backoff::Clock::now();
      if (options_.once || stop_requested()) break;
      deliver_leftovers();
    }
  } catch (const ServerError& error) {
    progress_.note(std::string("fatal: ") + error.what() + " (check SHEARFLOW_WORKER_TOKEN)");
    return 2;
  }
  progress_.note(stop_requested() ? "stopped on signal " + std::to_string(stop_signal_number())
                                  : "done");
  return left_undelivered ? 1 : 0;
}

}  // namespace shearflow::worker
