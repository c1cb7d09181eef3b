#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "token_auth.hpp"

namespace shearflow {

class Store;
class ProgressMeter;

struct HttpApiOptions {
  std::optional<std::string> web_root;           // static files served under /
  std::size_t max_body_bytes = 256u << 20;       // largest request body (checkpoints)
};

// The HTTP API of docs/API.md over cpp-httplib (kept out of this header). Every
// handler runs through one wrapper mapping exceptions to {"error": {code, message}}.
class HttpApi {
 public:
  HttpApi(Store& store, ProgressMeter& meter, TokenAuth auth, HttpApiOptions options = {});
  ~HttpApi();
  HttpApi(const HttpApi&) = delete;
  HttpApi& operator=(const HttpApi&) = delete;

  // Binds `host`:`port` (port 0: any free port); returns the bound port.
  int bind(const std::string& host, int port);
  // Serves until stop(); call after bind().
  void serve();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shearflow
