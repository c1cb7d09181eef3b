// shearflow-server: parses flags and wires the store, the lease sweeper and the HTTP API.
#include <arpa/inet.h>
#include <pthread.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include "http_api.hpp"
#include "lease_sweeper.hpp"
#include "progress_meter.hpp"
#include "sqlite_db.hpp"
#include "store.hpp"
#include "sweep_expansion.hpp"
#include "token_auth.hpp"

namespace {

constexpr const char* kUsage =
    "usage: shearflow-server --db PATH [--listen HOST:PORT] [--lease-seconds S]\n"
    "                        [--max-attempts N] [--admin-token-file FILE]\n"
    "                        [--worker-token-file FILE] [--read-token-file FILE]\n"
    "                        [--web-root DIR] [--allow-remote]\n"
    "                        [--tls-cert FILE --tls-key FILE]\n"
    "                        [--max-body-bytes N] [--max-jobs-per-sweep N]\n"
    "                        [--max-samples-per-batch N] [--max-checkpoint-bytes N]\n"
    "       shearflow-server --db PATH --rebuild-projections\n"
    "       shearflow-server backup --db PATH --out COPY  (online, while the server runs)\n"
    "Tokens come from SHEARFLOW_ADMIN_TOKEN / SHEARFLOW_WORKER_TOKEN or the files. Reads\n"
    "are open unless a read token is set (SHEARFLOW_READ_TOKEN or --read-token-file);\n"
    "then every GET of /api and /metrics needs the read, admin or worker token.\n"
    "--listen defaults to 127.0.0.1:8080; port 0 picks a free port. An address other\n"
    "than loopback also needs --allow-remote; serve it over HTTPS (--tls-cert and\n"
    "--tls-key, PEM files), or the tokens cross the network in clear text.\n"
    "Limits (413 beyond): body 64 MiB, 100000 jobs per sweep (at most), 10000 samples\n"
    "per batch, checkpoint 64 MiB.\n";

struct Flags {
  std::string db;
  std::string host = "127.0.0.1";
  int port = 8080;
  double lease_seconds = 60.0;
  int max_attempts = 5;
  std::optional<std::string> admin_token_file;
  std::optional<std::string> worker_token_file;
  std::optional<std::string> read_token_file;
  std::optional<std::string> web_root;
  bool allow_remote = false;
  std::optional<std::string> tls_cert_file;
  std::optional<std::string> tls_key_file;
  shearflow::RequestLimits limits;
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

// A positive byte or item count, at most `maximum`.
std::size_t parse_limit(const std::string& flag, const std::string& text, long long maximum) {
  try {
    std::size_t used = 0;
    const long long value = std::stoll(text, &used);
    if (used == text.size() && value >= 1 && value <= maximum)
      return static_cast<std::size_t>(value);
  } catch (const std::exception&) {
  }
  usage_error(flag + " = '" + text + "' must be an integer in [1, " + std::to_string(maximum) +
              "]");
}

// True for the addresses only this machine can reach: 127.0.0.0/8, ::1, localhost.
bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  in_addr address{};
  return inet_pton(AF_INET, host.c_str(), &address) == 1 && (ntohl(address.s_addr) >> 24) == 127;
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
      if (colon == std::string::npos || colon == 0)
        usage_error("--listen = '" + listen + "' must be HOST:PORT");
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
    } else if (flag == "--read-token-file") {
      flags.read_token_file = value();
    } else if (flag == "--web-root") {
      flags.web_root = value();
    } else if (flag == "--allow-remote") {
      flags.allow_remote = true;
    } else if (flag == "--tls-cert") {
      flags.tls_cert_file = value();
    } else if (flag == "--tls-key") {
      flags.tls_key_file = value();
    } else if (flag == "--max-body-bytes") {
      flags.limits.max_body_bytes = parse_limit(flag, value(), 1LL << 40);
    } else if (flag == "--max-jobs-per-sweep") {
      flags.limits.max_jobs_per_sweep =
          parse_limit(flag, value(), static_cast<long long>(shearflow::kMaxJobsPerSweep));
    } else if (flag == "--max-samples-per-batch") {
      flags.limits.max_samples_per_batch = parse_limit(flag, value(), 1LL << 30);
    } else if (flag == "--max-checkpoint-bytes") {
      flags.limits.max_checkpoint_bytes = parse_limit(flag, value(), 1LL << 40);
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
  if (flags.tls_cert_file.has_value() != flags.tls_key_file.has_value()) {
    usage_error(flags.tls_cert_file ? "--tls-cert needs --tls-key FILE too"
                                    : "--tls-key needs --tls-cert FILE too");
  }
  if (!flags.rebuild && !flags.allow_remote && !is_loopback_host(flags.host)) {
    usage_error("--listen " + flags.host + " is not a loopback address: it would let other " +
                "machines reach the server; add --allow-remote if that is meant");
  }
  return flags;
}

std::string token(const std::optional<std::string>& file, const char* variable, const char* flag) {
  if (file) return shearflow::read_token_file(*file);
  const char* value = std::getenv(variable);
  if (value && *value) return value;
  throw std::runtime_error(std::string("no token: set ") + variable + " or pass " + flag);
}

std::optional<std::string> optional_token(const std::optional<std::string>& file,
                                          const char* variable) {
  if (file) return shearflow::read_token_file(*file);
  const char* value = std::getenv(variable);
  if (value && *value) return std::string(value);
  return std::nullopt;
}

// `shearflow-server backup --db PATH --out COPY`: a consistent copy of the live database.
int backup_main(int argc, char** argv) {
  std::string db;
  std::string out;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if ((flag == "--db" || flag == "--out") && i + 1 < argc) {
      (flag == "--db" ? db : out) = argv[++i];
    } else {
      usage_error("backup: unknown or incomplete argument '" + flag + "'");
    }
  }
  if (db.empty() || out.empty()) usage_error("backup needs --db PATH and --out COPY");
  try {
    const auto started = std::chrono::steady_clock::now();
    const shearflow::BackupReport report = shearflow::backup_database(db, out);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::cout << "backed up " << db << " to " << out << ": " << report.pages << " pages, "
              << report.bytes << " bytes in " << report.steps << " steps, " << seconds
              << " s; quick_check ok" << std::endl;
    return 0;
  } catch (const std::exception& error) {
    std::cerr << "shearflow-server " << error.what() << std::endl;  // "backup: ..."
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "backup") return backup_main(argc - 1, argv + 1);
  const Flags flags = parse_flags(argc, argv);
  std::optional<shearflow::TlsFiles> tls;
  if (flags.tls_cert_file && !flags.rebuild) {
    tls = shearflow::TlsFiles{*flags.tls_cert_file, *flags.tls_key_file};
    try {
      const std::string warning = shearflow::check_tls_files(*tls);
      if (!warning.empty()) std::cerr << "shearflow-server: warning: " << warning << std::endl;
    } catch (const std::invalid_argument& error) {
      std::cerr << "shearflow-server: " << error.what() << "; nothing started" << std::endl;
      return 2;
    }
  } else if (flags.allow_remote && !flags.rebuild) {
    std::cerr << "shearflow-server: WARNING: --allow-remote without --tls-cert/--tls-key: the\n"
                 "  admin and worker tokens, and every sample, cross the network in clear text;\n"
                 "  anyone on the path can read them and submit or upload as you. Serve HTTPS\n"
                 "  (README, \"TLS between hosts\") unless the network is private and trusted.\n"
              << std::flush;
  }
  try {
    shearflow::Store store(flags.db, {flags.lease_seconds, flags.max_attempts});
    if (flags.rebuild) {
      const std::string before = store.projection_dump();
      const auto events = store.rebuild_projections();
      const bool same = store.projection_dump() == before;
      std::cout << "rebuilt projections of " << flags.db << " from " << events << " events; "
                << (same ? "identical to the previous projections"
                         : "they differ from the previous projections")
                << std::endl;
      return 0;
    }
    shearflow::TokenAuth auth(
        token(flags.admin_token_file, "SHEARFLOW_ADMIN_TOKEN", "--admin-token-file"),
        token(flags.worker_token_file, "SHEARFLOW_WORKER_TOKEN", "--worker-token-file"),
        optional_token(flags.read_token_file, "SHEARFLOW_READ_TOKEN"));

    // SIGINT/SIGTERM are taken by a waiting thread that stops the server cleanly.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    shearflow::ProgressMeter meter;
    shearflow::HttpApi api(store, meter, std::move(auth), {flags.web_root, flags.limits, tls});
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
    std::cout << "listening on " << (tls ? "https://" : "http://") << flags.host << ":" << port
              << std::endl;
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
