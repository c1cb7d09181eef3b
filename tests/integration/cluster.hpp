#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "net/http_client.hpp"

namespace shearflow::testing {

// A certificate and its private key, PEM files.
struct CertificateFiles {
  std::filesystem::path certificate;
  std::filesystem::path key;
};

// A self-signed certificate (its own CA) for the hosts in `subject_alt_name`, made with
// the openssl CLI as DIRECTORY/NAME.crt and DIRECTORY/NAME.key (an EC P-256 key).
CertificateFiles make_self_signed_certificate(
    const std::filesystem::path& directory, const std::string& name,
    const std::string& subject_alt_name = "DNS:localhost,IP:127.0.0.1");

// A real shearflow-server on a loopback port plus the worker processes of one test,
// each with its own working directory and log files under `work`. After use_tls() it
// serves HTTPS only and every client and worker of the cluster trusts its certificate.
class Cluster {
 public:
  static constexpr const char* kAdminToken = "test-admin-token";
  static constexpr const char* kWorkerToken = "test-worker-token";

  explicit Cluster(const std::string& test_name);
  ~Cluster();

  // Starts the server (again, on the same port and database after a kill) and waits
  // until /healthz answers.
  void start_server(const std::vector<std::string>& extra_flags = {});
  // HTTPS from the next start_server on (call before the first): a self-signed
  // certificate in work(), passed as --tls-cert/--tls-key and to clients as --ca-cert.
  void use_tls();
  const std::filesystem::path& ca_cert() const { return tls_.certificate; }
  ChildProcess& server() { return *server_; }
  // Starts a worker; `name` names its spool and log.
  ChildProcess& start_worker(const std::string& name, const std::vector<std::string>& extra_flags);
  std::filesystem::path spool_of(const std::string& name) const {
    return work_ / ("spool-" + name);
  }

  const std::string& url() const { return url_; }
  const std::filesystem::path& work() const { return work_; }
  std::filesystem::path db() const { return work_ / "shearflow.db"; }

  net::HttpClient admin() const { return client_with(kAdminToken); }
  net::HttpClient worker_client() const { return client_with(kWorkerToken); }
  net::HttpClient anonymous() const { return client_with(""); }
  // A client of this cluster's server sending `token` (trusting its CA under TLS).
  net::HttpClient client_with(const std::string& token) const {
    return net::HttpClient(url_, token, tls_.certificate.string());
  }

  // GET that must answer 200 with JSON.
  nlohmann::json get(const std::string& path) const;
  // POST /api/v1/sweeps with the admin token; the answer.
  nlohmann::json submit(const nlohmann::json& sweep) const;
  nlohmann::json job(const std::string& job_id) const { return get("/api/v1/jobs/" + job_id); }
  std::vector<nlohmann::json> jobs() const;
  std::vector<nlohmann::json> samples(const std::string& job_id) const;
  std::vector<std::string> event_types(const std::string& job_id) const;

  // The samples of an uninterrupted local `shearflow run` of `spec`.
  std::vector<nlohmann::json> reference_samples(const nlohmann::json& spec,
                                                const std::string& name) const;
  // Every table of the database as text, rows in key order (sqlite3 CLI).
  std::string dump_tables(const std::filesystem::path& db,
                          const std::vector<std::string>& tables) const;
  std::string log_tail(const ChildProcess& process) const;

 private:
  std::filesystem::path work_;
  int port_ = 0;
  std::string url_;
  CertificateFiles tls_;  // empty paths: plain HTTP
  std::unique_ptr<ChildProcess> server_;
  std::vector<std::unique_ptr<ChildProcess>> workers_;
  int server_starts_ = 0;
};

// Polls `condition` every 50 ms until it holds; false after `timeout_seconds`.
bool wait_until(const std::function<bool()>& condition, double timeout_seconds);

// Path of a built executable (shearflow, shearflow-server, shearflow-worker).
std::string binary(const std::string& name);

// A tiny sweep request: L_y 12, square cell, `t_end`, the given u values and seeds.
nlohmann::json tiny_sweep(const std::string& name, const std::vector<double>& u, int seeds,
                          double t_end);

}  // namespace shearflow::testing
