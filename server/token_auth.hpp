#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace shearflow {

enum class TokenScope { Admin, Worker, Read };
enum class AuthOutcome { Allowed, Missing, Invalid, WrongScope };

// Checks bearer tokens: admin scope (submit, cancel) and worker scope (leases,
// uploads); reads need no token unless a read token is set, and then any of the
// three. Comparisons take the same time whatever the token's content.
class TokenAuth {
 public:
  TokenAuth(std::string admin_token, std::string worker_token,
            std::optional<std::string> read_token = std::nullopt);

  bool reads_need_token() const { return read_token_.has_value(); }

  // `authorization` is the Authorization header's value, if any.
  AuthOutcome check(std::optional<std::string_view> authorization, TokenScope needed) const;

 private:
  std::string admin_token_;
  std::string worker_token_;
  std::optional<std::string> read_token_;
};

// Compares two strings in time independent of where they differ.
bool constant_time_equal(std::string_view a, std::string_view b);

// Reads a token from a file (trailing whitespace and newlines dropped); throws
// std::runtime_error if it is unreadable or empty.
std::string read_token_file(const std::string& path);

}  // namespace shearflow
