#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "tls_certificate.hpp"
#include "token_auth.hpp"

namespace shearflow {

class Store;
class ProgressMeter;

// Sizes beyond which a request is refused with 413, naming the limit. A checkpoint
// takes about 75 bytes per particle: the paper's cell (about 1300 disks) needs 100 kB,
// and the default 64 MiB holds L_y = 1000 at aspect 1 (about 800000 disks), while one
// request cannot exhaust the server's memory.
struct RequestLimits {
  std::size_t max_body_bytes = 64u << 20;        // any request body (--max-body-bytes)
  std::size_t max_jobs_per_sweep = 100000;       // grid points x seeds (--max-jobs-per-sweep)
  std::size_t max_samples_per_batch = 10000;     // samples in one upload (--max-samples-per-batch)
  std::size_t max_checkpoint_bytes = 64u << 20;  // one checkpoint (--max-checkpoint-bytes)
};

struct HttpApiOptions {
  std::optional<std::string> web_root;  // static files served under /
  RequestLimits limits;
  std::optional<TlsFiles> tls;  // HTTPS with these files; plain HTTP when absent
};

// The HTTP API of docs/API.md over cpp-httplib (kept out of this header). Every
// handler runs through one wrapper mapping exceptions to {"error": {code, message}}.
// With `tls` it speaks only HTTPS on its port (check_tls_files first: the constructor
// throws std::runtime_error if OpenSSL still refuses the files).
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
