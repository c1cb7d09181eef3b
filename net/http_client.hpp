#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

namespace shearflow::net {

// The answer to one HTTP request, whatever its status.
struct HttpResponse {
  int status = 0;
  std::string body;
  std::string content_type;

  bool ok() const { return status >= 200 && status < 300; }
};

// The server could not be reached, or the connection broke before an answer came.
class HttpTransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A small blocking HTTP/1.1 client for one server (base URL "http(s)://host:port[/prefix]"),
// sending an optional bearer token with every request over one keep-alive connection
// (reopened after 2 s idle). Hides cpp-httplib. Not thread-safe: one client per thread. Over
// https:// it checks the server's certificate and host name against the system's trust store, or
// only against the CA certificates in `ca_cert_file` (PEM; the `--ca-cert` flag) when set.
class HttpClient {
 public:
  // Throws std::invalid_argument for a URL that is not http(s)://host[:port][/prefix],
  // and naming --ca-cert for a CA file that cannot be read, holds no PEM certificate, or
  // comes with an http:// URL.
  explicit HttpClient(const std::string& base_url, std::string bearer_token = {},
                      const std::string& ca_cert_file = {});
  ~HttpClient();
  HttpClient(HttpClient&&) noexcept;
  HttpClient& operator=(HttpClient&&) noexcept;

  // Each throws HttpTransportError when no answer arrives; `path` starts with '/'.
  HttpResponse get(const std::string& path);
  HttpResponse post_json(const std::string& path, const std::string& json_body);
  HttpResponse put_binary(const std::string& path, std::span<const std::uint8_t> body);

  // Seconds to wait for the connection and for each read/write.
  void set_timeouts(double connect_seconds, double io_seconds);

  const std::string& base_url() const { return base_url_; }

 private:
  struct Impl;
  std::string base_url_;
  std::unique_ptr<Impl> impl_;
};

// The error message from a JSON error body `{"error": {"code", "message"}}`, or the
// body itself (shortened) when it has another shape.
std::string error_message(const HttpResponse& response);

}  // namespace shearflow::net
