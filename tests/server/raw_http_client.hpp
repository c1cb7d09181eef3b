#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace shearflow::testing {

struct RawHttpReply {
  int status = 0;
  std::string headers;
  std::string body;
  nlohmann::json json_body() const { return nlohmann::json::parse(body); }
};

// Sends `request` as it is (the whole request: line, headers, blank line, body) on its own
// loopback connection and reads the answer until the server closes it.
inline RawHttpReply raw_http_bytes(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket failed");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    throw std::runtime_error("connect failed");
  }
  for (std::size_t sent = 0; sent < request.size();) {
    const auto n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may answer (413) and close before the body is sent
    sent += static_cast<std::size_t>(n);
  }
  std::string response;
  char buffer[8192];
  for (;;) {
    const auto n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  RawHttpReply reply;
  const auto space = response.find(' ');
  if (space == std::string::npos) throw std::runtime_error("no HTTP status line");
  reply.status = std::stoi(response.substr(space + 1, 3));
  const auto end = response.find("\r\n\r\n");
  reply.headers = response.substr(0, end);
  reply.body = end == std::string::npos ? "" : response.substr(end + 4);
  return reply;
}

// One HTTP/1.1 request on its own loopback connection, written byte by byte so that a
// test controls every header (or leaves the Authorization header out); independent of
// the server's HTTP library. `authorization` is the whole header value when not empty.
inline RawHttpReply raw_http(int port, const std::string& method, const std::string& target,
                             const std::string& body = "", const std::string& authorization = "",
                             const std::string& content_type = "application/json") {
  std::string request = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" +
                        "Connection: close\r\nContent-Type: " + content_type + "\r\n" +
                        "Content-Length: " + std::to_string(body.size()) + "\r\n";
  if (!authorization.empty()) request += "Authorization: " + authorization + "\r\n";
  return raw_http_bytes(port, request + "\r\n" + body);
}

inline std::string bearer(const std::string& token) {
  return "Bearer " + token;
}

}  // namespace shearflow::testing
