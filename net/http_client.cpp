#include "net/http_client.hpp"

#include <httplib.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace shearflow::net {
namespace {

struct ParsedUrl {
  std::string scheme_host_port;  // what httplib::Client takes
  std::string path_prefix;       // "" or "/prefix", without a trailing '/'
  bool https = false;
};

ParsedUrl parse_base_url(const std::string& url) {
  const auto scheme_end = url.find("://");
  if (scheme_end == std::string::npos) {
    throw std::invalid_argument("server URL '" + url + "' must start with http:// or https://");
  }
  const std::string scheme = url.substr(0, scheme_end);
  if (scheme != "http" && scheme != "https") {
    throw std::invalid_argument("server URL '" + url + "' has scheme '" + scheme +
                                "'; use http or https");
  }
  const auto host_start = scheme_end + 3;
  const auto path_start = url.find('/', host_start);
  ParsedUrl parsed;
  parsed.https = scheme == "https";
  parsed.scheme_host_port = url.substr(0, path_start);
  if (parsed.scheme_host_port.size() == host_start) {
    throw std::invalid_argument("server URL '" + url + "' has no host");
  }
  if (path_start != std::string::npos) {
    parsed.path_prefix = url.substr(path_start);
    while (!parsed.path_prefix.empty() && parsed.path_prefix.back() == '/') {
      parsed.path_prefix.pop_back();
    }
  }
  return parsed;
}

// Throws unless `path` is a readable file with at least one PEM certificate.
void check_ca_cert_file(const std::string& path) {
  FILE* file = std::fopen(path.c_str(), "r");
  if (!file) throw std::invalid_argument("--ca-cert '" + path + "': cannot be read");
  X509* certificate = PEM_read_X509(file, nullptr, nullptr, nullptr);
  std::fclose(file);
  ERR_clear_error();
  if (!certificate) {
    throw std::invalid_argument("--ca-cert '" + path + "': holds no PEM certificate");
  }
  X509_free(certificate);
}

std::pair<time_t, time_t> split_seconds(double seconds) {
  const auto whole = static_cast<time_t>(seconds);
  return {whole, static_cast<time_t>((seconds - static_cast<double>(whole)) * 1e6)};
}

}  // namespace

struct HttpClient::Impl {
  Impl(const ParsedUrl& url, std::string token)
      : client(url.scheme_host_port),
        path_prefix(url.path_prefix),
        bearer_token(std::move(token)),
        https(url.https) {}

  httplib::Headers headers() const {
    httplib::Headers result;
    if (!bearer_token.empty()) result.emplace("Authorization", "Bearer " + bearer_token);
    return result;
  }

  HttpResponse finish(const httplib::Result& result, const char* method, const std::string& path) {
    last_request = std::chrono::steady_clock::now();
    if (!result) {
      std::string reason = httplib::to_string(result.error());
      if (result.error() == httplib::Error::SSLServerVerification) {
        const long verify = client.get_openssl_verify_result();
        reason = std::string("the server's TLS certificate was not accepted (") +
                 (verify == X509_V_OK ? "it does not name this host"
                                      : X509_verify_cert_error_string(verify)) +
                 "); --ca-cert names a CA to trust";
      } else if (result.error() == httplib::Error::SSLConnection) {
        reason = "TLS handshake failed (does the server speak https?)";
      }
      throw HttpTransportError(std::string(method) + " " + path + ": " + reason);
    }
    HttpResponse response;
    response.status = result->status;
    response.body = result->body;
    response.content_type = result->get_header_value("Content-Type");
    return response;
  }

  // A connection idle for longer than this is closed before the next request: the
  // server closes idle keep-alive connections after 5 s (cpp-httplib's default), and a
  // request sent just as it does would fail without an answer.
  static constexpr std::chrono::seconds kMaxIdle{2};

  void drop_idle_connection() {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_request > kMaxIdle) client.stop();
  }

  httplib::Client client;
  std::string path_prefix;
  std::string bearer_token;
  bool https;
  std::chrono::steady_clock::time_point last_request{};
};

HttpClient::HttpClient(const std::string& base_url, std::string bearer_token,
                       const std::string& ca_cert_file)
    : base_url_(base_url),
      impl_(std::make_unique<Impl>(parse_base_url(base_url), std::move(bearer_token))) {
  if (!ca_cert_file.empty()) {
    if (!impl_->https) {
      throw std::invalid_argument("--ca-cert '" + ca_cert_file +
                                  "' needs an https:// server URL, not '" + base_url + "'");
    }
    check_ca_cert_file(ca_cert_file);
    impl_->client.set_ca_cert_path(ca_cert_file);
  }
  impl_->client.enable_server_certificate_verification(true);
  // One connection for every request (until the server closes it): no TCP (and TLS)
  // handshake per heartbeat or upload.
  impl_->client.set_keep_alive(true);
  // A request goes out as two writes (headers, body): without TCP_NODELAY the body
  // waits for the server's delayed ACK of the headers (Nagle).
  impl_->client.set_tcp_nodelay(true);
  set_timeouts(3.0, 60.0);
}

HttpClient::~HttpClient() = default;
HttpClient::HttpClient(HttpClient&&) noexcept = default;
HttpClient& HttpClient::operator=(HttpClient&&) noexcept = default;

HttpResponse HttpClient::get(const std::string& path) {
  const std::string full = impl_->path_prefix + path;
  impl_->drop_idle_connection();
  return impl_->finish(impl_->client.Get(full, impl_->headers()), "GET", full);
}

HttpResponse HttpClient::post_json(const std::string& path, const std::string& json_body) {
  const std::string full = impl_->path_prefix + path;
  impl_->drop_idle_connection();
  return impl_->finish(impl_->client.Post(full, impl_->headers(), json_body, "application/json"),
                       "POST", full);
}

HttpResponse HttpClient::put_binary(const std::string& path, std::span<const std::uint8_t> body) {
  const std::string full = impl_->path_prefix + path;
  impl_->drop_idle_connection();
  return impl_->finish(
      impl_->client.Put(full, impl_->headers(), reinterpret_cast<const char*>(body.data()),
                        body.size(), "application/octet-stream"),
      "PUT", full);
}

void HttpClient::set_timeouts(double connect_seconds, double io_seconds) {
  const auto [connect_sec, connect_usec] = split_seconds(connect_seconds);
  const auto [io_sec, io_usec] = split_seconds(io_seconds);
  impl_->client.set_connection_timeout(connect_sec, connect_usec);
  impl_->client.set_read_timeout(io_sec, io_usec);
  impl_->client.set_write_timeout(io_sec, io_usec);
}

std::string error_message(const HttpResponse& response) {
  const auto parsed = nlohmann::json::parse(response.body, nullptr, false);
  if (parsed.is_object() && parsed.contains("error")) {
    const auto& error = parsed["error"];
    if (error.is_object() && error.contains("message") && error["message"].is_string()) {
      return error["message"].get<std::string>();
    }
    if (error.is_string()) return error.get<std::string>();
  }
  std::string text = response.body.substr(0, 300);
  if (text.empty()) text = "(empty body)";
  return text;
}

}  // namespace shearflow::net
