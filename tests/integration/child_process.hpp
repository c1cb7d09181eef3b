#pragma once

#include <sys/types.h>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace shearflow::testing {

// A real process started by a test: posix_spawn with extra environment variables,
// stdout and stderr appended to a log file. The destructor SIGKILLs and reaps it.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env,
               const std::filesystem::path& log_file);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int signal_number) const;
  // The exit status once the process has ended (128 + signal when killed), or nullopt
  // when it is still running after `timeout_seconds`.
  std::optional<int> wait(double timeout_seconds);
  bool running();
  const std::filesystem::path& log_file() const { return log_file_; }
  std::string log() const;

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_status_;
  std::filesystem::path log_file_;
};

// A loopback TCP port that was free a moment ago.
int free_loopback_port();

}  // namespace shearflow::testing
