// shearflow-server: parses flags and wires the store, the lease sweeper and the HTTP API.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <pthread.h>
#include <unistd.h>
#include <string>
#include <thread>

#include "http_api.hpp"
#include "lease_sweeper.hpp"
#include "progress_meter.hpp"
#include "store.hpp"
#include "token_auth.hpp"

namespace {

constexpr const char* kUsage =
    "usage: shearflow-server --db PATH [--listen HOST:PORT] [--lease-seconds S]\n"
    "                        [--max-attempts N] [--admin-token-file FILE]\n"
    "                        [--worker-token-file FILE] [--web-root DIR]\n"
    "       shearflow-server --db PATH --rebuild-projections\n"
    "Tokens come from SHEARFLOW_ADMIN_TOKEN / SHEARFLOW_WORKER_TOKEN or the files.\n"
    "--listen defaults to 127.0.0.1:8080; port 0 picks a free port.\n";

struct Flags {
  std::string db;
  std::string host = "127.0.0.1";
  int port = 8080;
  double lease_seconds = 60.0;
  int max_attempts = 5;
  std::optional<std::string> admin_token_file;
  std::optional<std::string> worker_token_file;
  std::optional<std::string> web_root;
  bool rebuild = false;
};

[[noreturn]] void usage_error(const std::string& message) {
  std::cerr << "shearflow-server: " << message << "\n" << kUsage;
  std::exit(2);
}

double parse_double(const std::string& flag, const std::string& text) {
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  usage_error(flag + " = '" + text + "' is not a number");
}

int parse_int(const std::string& flag, const std::string& text) {
  try {
    std::size_t used = 0;
    const int value = std::stoi(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  usage_error(flag + " = '" + text + "' is not an integer");
}

Flags parse_flags(int argc, char** argv) {
  Flags flags;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--db") {
      flags.db = value();
    } else if (flag == "--listen") {
      const std::string listen = value();
      const auto colon = listen.rfind(':');
      if (colon == std::string::npos || colon == 0) usage_error("--listen = '" + listen + "' must be HOST:PORT");
      flags.host = listen.substr(0, colon);
      flags.port = parse_int("--listen port", listen.substr(colon + 1));
    } else if (flag == "--lease-seconds") {
      flags.lease_seconds = parse_double(flag, value());
    } else if (flag == "--max-attempts") {
      flags.max_attempts = parse_int(flag, value());
    } else if (flag == "--admin-token-file") {
      flags.admin_token_file = value();
    } else if (flag == "--worker-token-file") {
      flags.worker_token_file = value();
    } else if (flag == "--web-root") {
      flags.web_root = value();
    } else if (flag == "--rebuild-projections") {
      flags.rebuild = true;
    } else if (flag == "--help" || flag == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else {
      usage_error("unknown flag '" + flag + "'");
    }
  }
  if (flags.db.empty()) usage_error("--db PATH is required");
  return flags;
}

std::string token(const std::optional<std::string>& file, const char* variable, const char* flag) {
  if (file) return shearflow::read_token_file(*file);
  const char* value = std::getenv(variable);
  if (value && *value) return value;
  throw std::runtime_error(std::string("no token: set ") + variable + " or pass " + flag);
}

}  // namespace

int main(int argc, char** argv) {
  const Flags flags = parse_flags(argc, argv);
  try {
    shearflow::Store store(flags.db, {flags.lease_seconds, flags.max_attempts});
    if (flags.rebuild) {
      const std::string before = store.projection_dump();
      const auto events = store.rebuild_projections();
      const bool same = store.projection_dump() == before;
      std::cout << "rebuilt projections of " << flags.db << " from " << events << " events; "
                << (same ? "identical to the previous projections" : "they differ from the previous projections")
                << std::endl;
      return 0;
    }
    shearflow::TokenAuth auth(token(flags.admin_token_file, "SHEARFLOW_ADMIN_TOKEN", "--admin-token-file"),
                              token(flags.worker_token_file, "SHEARFLOW_WORKER_TOKEN", "--worker-token-file"));

    // SIGINT/SIGTERM are taken by a waiting thread that stops the server cleanly.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    shearflow::ProgressMeter meter;
    shearflow::HttpApi api(store, meter, std::move(auth), {flags.web_root});
    const int port = api.bind(flags.host, flags.port);
    shearflow::LeaseSweeper sweeper(store, std::min(1.0, flags.lease_seconds / 4.0));
    std::atomic<bool> signalled{false};
    std::thread signal_waiter([&] {
      int received = 0;
      sigwait(&signals, &received);
      if (signalled.exchange(true)) return;  // woken by main below
      std::cerr << "shearflow-server: signal " << received << ", stopping" << std::endl;
      api.stop();
    });
    std::cout << "listening on http://" << flags.host << ":" << port << std::endl;
    api.serve();
    // serve() also returns if the accept loop failed; wake the signal thread so it ends.
    if (!signalled.exchange(true)) kill(getpid(), SIGTERM);
    signal_waiter.join();
    return 0;
  } catch (const std::exception& error) {
    std::cerr << "shearflow-server: " << error.what() << std::endl;
    return 1;
  }
}
