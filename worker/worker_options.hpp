#pragma once

#include <filesystem>
#include <string>

namespace shearflow::worker {

// What shearflow-worker is told on its command line and in its environment.
struct WorkerOptions {
  std::string server_url;
  std::string ca_cert_file;  // --ca-cert: PEM CAs trusted for https:// ("": the system's)
  std::string token;         // SHEARFLOW_WORKER_TOKEN
  std::filesystem::path spool_directory;  // pending uploads, one directory per attempt
  std::string worker_name;                // "hostname:pid" unless set
  bool once = false;                      // exit after one job, or when none is queued
  double exit_when_idle = 0.0;            // exit 0 after this long with no job leased (0: never)
  double checkpoint_interval = 60.0;      // wall-clock seconds between checkpoints
  double upload_interval = 3.0;           // wall-clock seconds between sample batches
  double idle_poll_interval = 2.0;        // wait before asking again when no job is queued
  double shutdown_timeout = 30.0;         // how long a signalled worker tries to deliver
  double progress_interval = 5.0;         // seconds between progress lines
};

}  // namespace shearflow::worker
