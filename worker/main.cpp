// shearflow-worker: pulls jobs from a shearflow server and runs them.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "stop_signal.hpp"
#include "worker.hpp"

namespace {

void print_usage() {
  std::fprintf(stderr,
               "usage: shearflow-worker --server URL [--once] [--spool DIR]\n"
               "                        [--checkpoint-interval SECONDS] [--upload-interval "
               "SECONDS]\n"
               "                        [--name NAME] [--ca-cert FILE] [--exit-when-idle SECONDS]\n"
               "The worker token is read from SHEARFLOW_WORKER_TOKEN.\n"
               "  --once                 exit after one job, or at once when none is queued\n"
               "  --spool DIR            pending uploads (default ./shearflow-spool)\n"
               "  --checkpoint-interval  wall-clock seconds between checkpoints (default 60)\n"
               "  --upload-interval      wall-clock seconds between sample batches (default 3)\n"
               "  --ca-cert FILE         PEM CA certificates to trust for an https:// server\n"
               "                         (default: the system's trust store)\n"
               "  --exit-when-idle       exit 0 once the server has had no job for this worker\n"
               "                         for SECONDS (since it started or its last job ended)\n"
               "SIGTERM, SIGINT, SIGUSR1: checkpoint, release the lease, exit 0.\n");
}

double parse_seconds(const char* flag, const char* text) {
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(value > 0.0)) {
    throw std::invalid_argument(std::string(flag) + " '" + text +
                                "' must be a positive number of seconds");
  }
  return value;
}

}  // namespace

int main(int argc, char** argv) {
  using shearflow::worker::WorkerOptions;
  WorkerOptions options;
  options.spool_directory = "shearflow-spool";
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string flag = argv[i];
      auto value = [&]() -> const char* {
        if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
        return argv[++i];
      };
      if (flag == "--server") {
        options.server_url = value();
      } else if (flag == "--once") {
        options.once = true;
      } else if (flag == "--spool") {
        options.spool_directory = value();
      } else if (flag == "--checkpoint-interval") {
        options.checkpoint_interval = parse_seconds("--checkpoint-interval", value());
      } else if (flag == "--upload-interval") {
        options.upload_interval = parse_seconds("--upload-interval", value());
      } else if (flag == "--exit-when-idle") {
        options.exit_when_idle = parse_seconds("--exit-when-idle", value());
      } else if (flag == "--name") {
        options.worker_name = value();
      } else if (flag == "--ca-cert") {
        options.ca_cert_file = value();
      } else if (flag == "--help" || flag == "-h") {
        print_usage();
        return 0;
      } else {
        throw std::invalid_argument("unknown option '" + flag + "'");
      }
    }
    if (options.server_url.empty()) throw std::invalid_argument("--server URL is required");
    if (const char* token = std::getenv("SHEARFLOW_WORKER_TOKEN")) options.token = token;
    if (options.token.empty()) {
      std::fprintf(stderr, "shearflow-worker: warning: SHEARFLOW_WORKER_TOKEN is not set\n");
    }
    shearflow::worker::install_stop_signal_handlers();
    shearflow::worker::Worker worker(options);
    return worker.run();
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "shearflow-worker: %s\n\n", error.what());
    print_usage();
    return 2;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "shearflow-worker: error: %s\n", error.what());
    return 1;
  }
}
