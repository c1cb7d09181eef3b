#pragma once

#include "backoff.hpp"
#include "progress_reporter.hpp"
#include "server_api.hpp"
#include "worker_options.hpp"

namespace shearflow::worker {

// The pull loop of shearflow-worker: lease a job, run it, lease again; deliver what
// a previous run left in the spool; wait with backoff while the server is away.
class Worker {
 public:
  explicit Worker(WorkerOptions options);

  // Runs until a stop signal, after one job with --once, or once idle for
  // --exit-when-idle seconds. Returns the exit status:
  // 0 done or stopped cleanly, 1 uploads left undelivered, 2 the token was refused.
  int run();

 private:
  // Sends the entries of spools no running process owns; drops those of lost leases.
  void deliver_leftovers();
  void nap(double seconds) const;

  WorkerOptions options_;
  ServerApi api_;
  Backoff backoff_;
  ProgressReporter progress_;
};

// "hostname:pid", the worker's name in leases.
std::string default_worker_name();

}  // namespace shearflow::worker
