#include "spool.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace shearflow::worker {
namespace {

namespace fs = std::filesystem;

constexpr const char* kEntrySuffix = ".entry";
constexpr const char* kLeaseFile = "lease.json";
constexpr const char* kLockFile = "lock";

[[noreturn]] void throw_errno(const std::string& what, const fs::path& path) {
  throw std::runtime_error("spool: " + what + " " + path.string() + ": " + std::strerror(errno));
}

// Writes `content` to `target` atomically and durably: temp file, fsync, rename, fsync dir.
void write_durably(const fs::path& target, const std::string& content) {
  const fs::path temporary = target.string() + ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno("cannot create", temporary);
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      throw_errno("cannot write", temporary);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    throw_errno("cannot fsync", temporary);
  }
  ::close(fd);
  if (::rename(temporary.c_str(), target.c_str()) != 0) throw_errno("cannot rename", temporary);
  const int dir_fd = ::open(target.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) throw_errno("cannot open", target.parent_path());
  ::fsync(dir_fd);
  ::close(dir_fd);
}

std::string read_whole(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("spool: cannot read " + path.string());
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

// Opens and flock()s the directory's lock file; -1 when another process holds it.
int try_lock(const fs::path& directory) {
  const fs::path lock_path = directory / kLockFile;
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno("cannot open", lock_path);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::string directory_name(const std::string& job_id, std::uint64_t attempt) {
  return job_id + ".a" + std::to_string(attempt);
}

}  // namespace

JobSpool::JobSpool(fs::path directory, int lock_fd, std::string job_id, std::uint64_t attempt)
    : directory_(std::move(directory)),
      lock_fd_(lock_fd),
      job_id_(std::move(job_id)),
      attempt_(attempt) {
  load_entries();
}

JobSpool::JobSpool(JobSpool&& other) noexcept
    : directory_(std::move(other.directory_)),
      lock_fd_(std::exchange(other.lock_fd_, -1)),
      job_id_(std::move(other.job_id_)),
      attempt_(other.attempt_),
      next_sequence_(other.next_sequence_),
      files_(std::move(other.files_)) {}

JobSpool& JobSpool::operator=(JobSpool&& other) noexcept {
  if (this != &other) {
    if (lock_fd_ >= 0) ::close(lock_fd_);
    directory_ = std::move(other.directory_);
    lock_fd_ = std::exchange(other.lock_fd_, -1);
    job_id_ = std::move(other.job_id_);
    attempt_ = other.attempt_;
    next_sequence_ = other.next_sequence_;
    files_ = std::move(other.files_);
  }
  return *this;
}

JobSpool::~JobSpool() {
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

JobSpool JobSpool::open(const fs::path& root, const std::string& job_id, std::uint64_t attempt) {
  if (job_id.empty() || job_id.find('/') != std::string::npos || job_id[0] == '.') {
    throw std::invalid_argument("spool: job id '" + job_id + "' cannot name a directory");
  }
  const fs::path directory = root / directory_name(job_id, attempt);
  fs::create_directories(directory);
  const int fd = try_lock(directory);
  if (fd < 0) {
    throw std::runtime_error("spool: " + directory.string() + " is locked by another process");
  }
  const fs::path lease_path = directory / kLeaseFile;
  if (!fs::exists(lease_path)) {
    const nlohmann::json lease = {{"job_id", job_id}, {"attempt", attempt}};
    write_durably(lease_path, lease.dump());
  }
  return JobSpool(directory, fd, job_id, attempt);
}

std::optional<JobSpool> JobSpool::adopt(const fs::path& directory) {
  std::error_code error;
  if (!fs::is_regular_file(directory / kLeaseFile, error)) return std::nullopt;
  int fd = -1;
  try {
    fd = try_lock(directory);
  } catch (const std::runtime_error&) {
    return std::nullopt;  // removed by its owner meanwhile
  }
  if (fd < 0) return std::nullopt;
  try {
    // The owner may have removed the directory between our check and our lock.
    const auto lease = nlohmann::json::parse(read_whole(directory / kLeaseFile));
    return JobSpool(directory, fd, lease.at("job_id").get<std::string>(),
                    lease.at("attempt").get<std::uint64_t>());
  } catch (const std::exception&) {
    ::close(fd);
    return std::nullopt;
  }
}

std::vector<fs::path> JobSpool::list(const fs::path& root) {
  std::vector<fs::path> directories;
  std::error_code error;
  if (!fs::is_directory(root, error)) return directories;
  for (const auto& item : fs::directory_iterator(root, error)) {
    if (item.is_directory(error) && fs::exists(item.path() / kLeaseFile, error)) {
      directories.push_back(item.path());
    }
  }
  std::sort(directories.begin(), directories.end());
  return directories;
}

void JobSpool::load_entries() {
  std::vector<fs::path> entries;
  for (const auto& item : fs::directory_iterator(directory_)) {
    const std::string name = item.path().filename().string();
    if (name.size() > std::strlen(kEntrySuffix) && name.ends_with(kEntrySuffix)) {
      entries.push_back(item.path());
    } else if (name.ends_with(".tmp")) {
      fs::remove(item.path());  // a write that never completed
    }
  }
  // Names are zero-padded sequence numbers, so name order is upload order.
  std::sort(entries.begin(), entries.end());
  files_.assign(entries.begin(), entries.end());
  if (!files_.empty()) {
    next_sequence_ = std::stoull(files_.back().filename().string()) + 1;
  }
}

void JobSpool::append(const std::string& kind, const std::string& method, const std::string& path,
                      const std::string& body) {
  if (lock_fd_ < 0) throw std::logic_error("spool: append after remove_all");
  char name[32];
  std::snprintf(name, sizeof name, "%020llu", static_cast<unsigned long long>(next_sequence_));
  const fs::path target = directory_ / (std::string(name) + kEntrySuffix);
  // Header line (JSON), then the body bytes.
  const nlohmann::json header = {{"kind", kind}, {"method", method}, {"path", path}};
  write_durably(target, header.dump() + "\n" + body);
  files_.push_back(target);
  ++next_sequence_;
}

std::optional<SpoolEntry> JobSpool::front() const {
  if (files_.empty()) return std::nullopt;
  const fs::path& file = files_.front();
  const std::string content = read_whole(file);
  const auto newline = content.find('\n');
  if (newline == std::string::npos) {
    throw std::runtime_error("spool: entry " + file.string() + " has no header line");
  }
  const auto header = nlohmann::json::parse(content.substr(0, newline));
  SpoolEntry entry;
  entry.sequence = std::stoull(file.filename().string());
  entry.kind = header.at("kind").get<std::string>();
  entry.method = header.at("method").get<std::string>();
  entry.path = header.at("path").get<std::string>();
  entry.body = content.substr(newline + 1);
  return entry;
}

void JobSpool::pop_front() {
  if (files_.empty()) return;
  std::error_code error;
  fs::remove(files_.front(), error);
  files_.pop_front();
}

void JobSpool::remove_all() {
  std::error_code error;
  fs::remove_all(directory_, error);
  files_.clear();
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
}

}  // namespace shearflow::worker
