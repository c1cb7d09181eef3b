#pragma once

#include <httplib.h>

namespace shearflow {

// A plain-HTTP httplib::Server whose keep-alive connections wait for their next request
// in one blocking poll(2). cpp-httplib 0.11 waits in a loop of 10 ms polls and 1 ms
// sleeps instead: with 500 keep-alive workers that is some 45,000 wake-ups a second,
// which took most of the server's CPU (perf, docs/RELIABILITY.md). Requests are parsed
// and routed by httplib itself (process_request); only the wait and the socket reads
// and writes are ours.
class KeepAliveServer : public httplib::Server {
 public:
  KeepAliveServer();
  ~KeepAliveServer() override;
  KeepAliveServer(const KeepAliveServer&) = delete;
  KeepAliveServer& operator=(const KeepAliveServer&) = delete;

  // Wakes every connection waiting for a request and lets none wait again, so that
  // stop() finds no thread parked on an idle client. Call before stop().
  void close_idle_connections();

 private:
  bool process_and_close_socket(socket_t sock) override;

  int wake_fd_ = -1;  // an eventfd, readable from close_idle_connections() on
};

}  // namespace shearflow
