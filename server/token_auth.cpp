#include "token_auth.hpp"

#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "sha256.hpp"

namespace shearflow {

bool constant_time_equal(std::string_view a, std::string_view b) {
  // Comparing fixed-size digests hides the lengths as well as the contents.
  const auto digest_a = sha256(a);
  const auto digest_b = sha256(b);
  unsigned difference = 0;
  for (std::size_t i = 0; i < digest_a.size(); ++i) difference |= digest_a[i] ^ digest_b[i];
  return difference == 0;
}

TokenAuth::TokenAuth(std::string admin_token, std::string worker_token,
                     std::optional<std::string> read_token)
    : admin_token_(std::move(admin_token)),
      worker_token_(std::move(worker_token)),
      read_token_(std::move(read_token)) {
  if (admin_token_.empty() || worker_token_.empty()) {
    throw std::invalid_argument("tokens: both the admin and the worker token must be non-empty");
  }
  if (read_token_ && read_token_->empty()) {
    throw std::invalid_argument("tokens: the read token, when set, must be non-empty");
  }
}

AuthOutcome TokenAuth::check(std::optional<std::string_view> authorization,
                             TokenScope needed) const {
  if (needed == TokenScope::Read && !read_token_) return AuthOutcome::Allowed;
  if (!authorization || authorization->empty()) return AuthOutcome::Missing;
  std::string_view header = *authorization;
  constexpr std::string_view prefix = "bearer ";
  if (header.size() <= prefix.size()) return AuthOutcome::Invalid;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(header[i])) != prefix[i]) {
      return AuthOutcome::Invalid;
    }
  }
  const std::string_view token = header.substr(prefix.size());
  const bool is_admin = constant_time_equal(token, admin_token_);
  const bool is_worker = constant_time_equal(token, worker_token_);
  // Evaluated whatever the outcome above, so the time taken does not tell which matched.
  const bool is_reader = read_token_ && constant_time_equal(token, *read_token_);
  bool allowed = false;
  switch (needed) {
    case TokenScope::Admin:
      allowed = is_admin;
      break;
    case TokenScope::Worker:
      allowed = is_worker;
      break;
    case TokenScope::Read:
      allowed = is_admin || is_worker || is_reader;
      break;
  }
  if (allowed) return AuthOutcome::Allowed;
  return (is_admin || is_worker || is_reader) ? AuthOutcome::WrongScope : AuthOutcome::Invalid;
}

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("token file '" + path + "' cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string token = buffer.str();
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  if (token.empty()) throw std::runtime_error("token file '" + path + "' is empty");
  return token;
}

}  // namespace shearflow
