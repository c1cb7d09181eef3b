#pragma once

#include <stdexcept>
#include <string>

namespace shearflow {

// The named job, sweep or checkpoint does not exist (HTTP 404).
class NotFoundError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The request is well-formed but contradicts the job's current state: a stale
// attempt, an expired lease, a job that is not running, missing samples (HTTP 409).
class ConflictError : public std::runtime_error {
 public:
  ConflictError(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

// The upload is well-formed JSON or bytes but its content is unacceptable: a sample
// index gap, a corrupted checkpoint, a checkpoint of another spec (HTTP 422).
class UnprocessableError : public std::runtime_error {
 public:
  UnprocessableError(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

// A request larger than a configured limit (HTTP 413). The message names the limit,
// its value and the flag that sets it. An invalid_argument, so that code which only
// knows "bad input" still refuses it.
class LimitExceededError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The database cannot take the write: its disk is full (HTTP 503). The transaction was
// rolled back; what was stored before is intact, and the same request may be retried.
class StorageFullError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace shearflow
