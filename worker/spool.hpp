#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace shearflow::worker {

// One pending upload: an HTTP request kept on disk until the server acknowledges it.
struct SpoolEntry {
  std::uint64_t sequence = 0;  // position in the job's upload order
  std::string kind;            // "samples", "checkpoint", "complete", "release", "fail"
  std::string method;          // "POST" or "PUT"
  std::string path;            // request path with query
  std::string body;            // JSON text or binary checkpoint bytes
};

// The on-disk queue of one leased attempt's uploads, oldest first, in the directory
// ROOT/JOB.aATTEMPT. Each entry is written to a temporary file, fsynced and renamed,
// so a crash leaves whole entries only. The directory is flock()ed while a process
// owns it; a dead worker's directory can be adopted by the next one.
class JobSpool {
 public:
  // Creates (or reopens, keeping its entries) the spool of one attempt and locks it.
  // Throws std::runtime_error when the directory is locked by another process.
  static JobSpool open(const std::filesystem::path& root, const std::string& job_id,
                       std::uint64_t attempt);
  // Locks a leftover spool directory; nullopt when another process holds it or it is
  // not a spool.
  static std::optional<JobSpool> adopt(const std::filesystem::path& directory);
  // The job spool directories under `root`, in name order.
  static std::vector<std::filesystem::path> list(const std::filesystem::path& root);

  JobSpool(JobSpool&&) noexcept;
  JobSpool& operator=(JobSpool&&) noexcept;
  ~JobSpool();

  // Appends an entry durably (write, fsync, rename, fsync the directory).
  void append(const std::string& kind, const std::string& method, const std::string& path,
              const std::string& body);
  // The oldest entry, read from disk; nullopt when the spool is empty.
  std::optional<SpoolEntry> front() const;
  // Forgets the oldest entry once the server has acknowledged it.
  void pop_front();
  bool empty() const { return files_.empty(); }
  std::size_t size() const { return files_.size(); }
  // Deletes every entry and the directory; the spool is unusable afterwards.
  void remove_all();

  const std::string& job_id() const { return job_id_; }
  std::uint64_t attempt() const { return attempt_; }
  const std::filesystem::path& directory() const { return directory_; }

 private:
  JobSpool(std::filesystem::path directory, int lock_fd, std::string job_id, std::uint64_t attempt);
  void load_entries();

  std::filesystem::path directory_;
  int lock_fd_ = -1;
  std::string job_id_;
  std::uint64_t attempt_ = 0;
  std::uint64_t next_sequence_ = 0;
  std::deque<std::filesystem::path> files_;
};

}  // namespace shearflow::worker
