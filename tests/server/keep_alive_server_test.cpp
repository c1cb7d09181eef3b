#include "keep_alive_server.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>
#include <thread>

namespace shearflow {
namespace {

// A KeepAliveServer on a free loopback port, serving on its own thread: GET /hello
// answers "hello", POST /size the size of the body it read.
class KeepAliveServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_.Get("/hello", [](const httplib::Request&, httplib::Response& res) {
      res.set_content("hello", "text/plain");
    });
    server_.Post("/size", [](const httplib::Request& req, httplib::Response& res) {
      res.set_content(std::to_string(req.body.size()), "text/plain");
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    ASSERT_GT(port_, 0);
    serving_ = std::thread([this] { server_.listen_after_bind(); });
    while (!server_.is_running()) std::this_thread::yield();
  }
  void TearDown() override {
    server_.close_idle_connections();
    server_.stop();
    serving_.join();
  }

  // A connected loopback socket to the server.
  int connect_to_server() const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port_));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    return fd;
  }

  static void send_all(int fd, const std::string& bytes) {
    for (std::size_t sent = 0; sent < bytes.size();) {
      const auto n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      ASSERT_GT(n, 0);
      sent += static_cast<std::size_t>(n);
    }
  }

  // Everything the server sends until it closes the connection.
  static std::string read_until_closed(int fd) {
    std::string received;
    char buffer[8192];
    for (;;) {
      const auto n = ::recv(fd, buffer, sizeof buffer, 0);
      if (n <= 0) break;
      received.append(buffer, static_cast<std::size_t>(n));
    }
    return received;
  }

  static std::size_t count(const std::string& text, const std::string& word) {
    std::size_t found = 0;
    for (auto at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++found;
    return found;
  }

  KeepAliveServer server_;
  int port_ = 0;
  std::thread serving_;
};

TEST_F(KeepAliveServerTest, AnswersRequestsSentTogetherOnOneConnectionInOrder) {
  const int fd = connect_to_server();
  // Three requests in one write: the second and third arrive in the read buffer with
  // the first, so they must be served without waiting for the socket again.
  send_all(fd,
           "GET /hello HTTP/1.1\r\nHost: x\r\n\r\n"
           "POST /size HTTP/1.1\r\nHost: x\r\nContent-Length: 3\r\n\r\nabc"
           "GET /hello HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  const std::string answers = read_until_closed(fd);
  ::close(fd);
  EXPECT_EQ(count(answers, "HTTP/1.1 200 OK"), 3u) << answers;
  const auto first = answers.find("hello");
  const auto size = answers.find("\r\n\r\n3", first);
  const auto last = answers.find("hello", first + 1);
  EXPECT_NE(first, std::string::npos);
  EXPECT_NE(size, std::string::npos);
  EXPECT_NE(last, std::string::npos);
  EXPECT_LT(size, last);
}

TEST_F(KeepAliveServerTest, ReadsABodyManyTimesLargerThanItsReadBuffer) {
  const std::string body(1 << 20, 'x');
  const int fd = connect_to_server();
  send_all(fd, "POST /size HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Length: " +
                   std::to_string(body.size()) + "\r\n\r\n" + body);
  const std::string answer = read_until_closed(fd);
  ::close(fd);
  EXPECT_NE(answer.find("HTTP/1.1 200 OK"), std::string::npos) << answer;
  EXPECT_NE(answer.find("\r\n\r\n" + std::to_string(body.size())), std::string::npos) << answer;
}

TEST_F(KeepAliveServerTest, KeepsOneConnectionOpenAcrossRequestsAndClosesItWhenTheServerStops) {
  const int fd = connect_to_server();
  for (int request = 0; request < 3; ++request) {
    send_all(fd, "GET /hello HTTP/1.1\r\nHost: x\r\n\r\n");
    std::string answer;
    char buffer[4096];
    while (answer.find("hello") == std::string::npos) {
      const auto n = ::recv(fd, buffer, sizeof buffer, 0);
      ASSERT_GT(n, 0) << "the connection closed after " << request << " requests";
      answer.append(buffer, static_cast<std::size_t>(n));
    }
    EXPECT_EQ(answer.find("Connection: close"), std::string::npos) << answer;
  }
  // The connection now waits for a fourth request; stopping the server ends the wait
  // and closes it (TearDown joins the serving thread after the same calls).
  server_.close_idle_connections();
  EXPECT_EQ(read_until_closed(fd), "");
  ::close(fd);
}

}  // namespace
}  // namespace shearflow
