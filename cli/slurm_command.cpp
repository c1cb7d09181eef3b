// shearflow slurm: the sbatch line that starts a job array of workers sized to the
// server's queue, printed or (--submit) run.
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "net/http_client.hpp"

extern char** environ;

namespace shearflow::cli {
namespace {

using nlohmann::json;

struct SlurmOptions {
  std::string server_url;
  std::string ca_cert_file;  // --ca-cert: PEM CAs trusted for https:// ("": the system's)
  int max_tasks = 100;
  int time_limit_minutes = 24 * 60;  // the script's own --time
  std::string script = "scripts/slurm-workers.sbatch";
  bool submit = false;
};

int positive_integer(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  int value = 0;
  try {
    value = std::stoi(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || value < 1) {
    throw std::invalid_argument(flag + " '" + text + "' must be a positive integer");
  }
  return value;
}

void print_slurm_usage() {
  std::fprintf(stderr,
               "usage: shearflow slurm --server URL [--max-tasks N] [--time-limit MINUTES]\n"
               "                       [--script PATH] [--ca-cert FILE] [--submit]\n"
               "Prints the sbatch line for a job array of workers: one task a queued or\n"
               "running job, at most --max-tasks (default 100), each with --time-limit\n"
               "minutes (default 1440) and SIGUSR1 early enough to checkpoint. --submit runs\n"
               "it; --script defaults to scripts/slurm-workers.sbatch.\n");
}

SlurmOptions parse_slurm_options(int argc, char** argv) {
  SlurmOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("flag " + flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--server") {
      options.server_url = value();
    } else if (flag == "--max-tasks") {
      options.max_tasks = positive_integer(flag, value());
    } else if (flag == "--time-limit") {
      options.time_limit_minutes = positive_integer(flag, value());
    } else if (flag == "--script") {
      options.script = value();
    } else if (flag == "--ca-cert") {
      options.ca_cert_file = value();
    } else if (flag == "--submit") {
      options.submit = true;
    } else if (flag == "--help" || flag == "-h") {
      print_slurm_usage();
      std::exit(0);
    } else {
      throw std::invalid_argument("unknown argument '" + flag + "'");
    }
  }
  if (options.server_url.empty()) {
    if (const char* url = std::getenv("SHEARFLOW_SERVER")) options.server_url = url;
  }
  if (options.server_url.empty()) {
    throw std::invalid_argument("--server URL is required (or set SHEARFLOW_SERVER)");
  }
  return options;
}

// Jobs that want a worker now: queued ones and running ones (a running job's task
// may leave at its limit and the job then needs another).
long long jobs_wanting_workers(const SlurmOptions& options) {
  net::HttpClient client(options.server_url, "", options.ca_cert_file);
  const net::HttpResponse response = client.get("/api/v1/status");
  if (!response.ok()) {
    throw std::runtime_error("status: server answered " + std::to_string(response.status));
  }
  const json status = json::parse(response.body);
  const json by_state = status.value("jobs_by_state", json::object());
  return by_state.value("queued", 0LL) + by_state.value("running", 0LL);
}

// Single quotes for the shell, so the printed line can be pasted as it is.
std::string shell_quoted(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-./:=@,+") == std::string::npos) {
    return word;
  }
  std::string quoted = "'";
  for (const char c : word) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

// Runs argv (sbatch) and returns its exit status.
int run_program(const std::vector<std::string>& words) {
  std::vector<char*> args;
  for (const std::string& word : words) args.push_back(const_cast<char*>(word.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int error = ::posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ);
  if (error != 0) {
    throw std::runtime_error("cannot run " + words[0] + ": " + std::strerror(error));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid failed");
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Seconds before the time limit at which Slurm is asked to send SIGUSR1.
int warning_lead_seconds(int time_limit_minutes) {
  // Slurm may send the --signal warning up to 60 s early, and a signalled worker may
  // take up to 30 s (its shutdown timeout) to checkpoint and deliver: 120 s at the
  // least, 5 % of a long limit up to 10 minutes, never more than half the limit.
  const int limit_seconds = time_limit_minutes * 60;
  const int lead = std::clamp(limit_seconds / 20, 120, 600);
  return std::max(1, std::min(lead, limit_seconds / 2));
}

// The sbatch command line, word by word.
std::vector<std::string> sbatch_line(int array_tasks, int time_limit_minutes,
                                     const std::string& script, const std::string& server_url) {
  return {"sbatch",
          "--array=1-" + std::to_string(array_tasks),
          "--time=" + std::to_string(time_limit_minutes),
          "--signal=B:USR1@" + std::to_string(warning_lead_seconds(time_limit_minutes)),
          script,
          server_url};
}

}  // namespace

int slurm_command(int argc, char** argv) {
  const SlurmOptions options = parse_slurm_options(argc, argv);
  const long long wanting = jobs_wanting_workers(options);
  if (wanting == 0) {
    std::fprintf(stderr, "shearflow slurm: %s has no queued or running job; nothing to start\n",
                 options.server_url.c_str());
    return 0;
  }
  const int tasks = static_cast<int>(std::min<long long>(wanting, options.max_tasks));
  const auto words =
      sbatch_line(tasks, options.time_limit_minutes, options.script, options.server_url);
  std::string line;
  for (const std::string& word : words) {
    if (!line.empty()) line += ' ';
    line += shell_quoted(word);
  }
  std::printf("%s\n", line.c_str());
  if (!options.submit) return 0;
  std::fflush(stdout);
  return run_program(words);
}

}  // namespace shearflow::cli
