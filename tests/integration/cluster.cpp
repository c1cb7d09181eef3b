#include "cluster.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace shearflow::testing {

namespace fs = std::filesystem;
using nlohmann::json;

std::string binary(const std::string& name) {
  return std::string(SHEARFLOW_BIN_DIR) + "/" + name;
}

bool wait_until(const std::function<bool()>& condition, double timeout_seconds) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(timeout_seconds * 1000));
  while (std::chrono::steady_clock::now() < deadline) {
    try {
      if (condition()) return true;
    } catch (const net::HttpTransportError&) {
      // The server may be restarting; ask again.
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

json tiny_sweep(const std::string& name, const std::vector<double>& u, int seeds, double t_end) {
  return json{
      {"name", name},
      {"base",
       {{"phi", 0.9}, {"L_y", 12.0}, {"aspect", 1.0}, {"t_end", t_end}, {"sample_interval", 10.0}}},
      {"grid", {{"u", u}}},
      {"seeds", seeds}};
}

CertificateFiles make_self_signed_certificate(const fs::path& directory, const std::string& name,
                                              const std::string& subject_alt_name) {
  const CertificateFiles files{directory / (name + ".crt"), directory / (name + ".key")};
  const std::string command =
      "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 2 -subj "
      "/CN=" +
      name + " -addext subjectAltName=" + subject_alt_name + " -keyout '" + files.key.string() +
      "' -out '" + files.certificate.string() + "' > '" +
      (directory / (name + ".openssl.log")).string() + "' 2>&1";
  if (std::system(command.c_str()) != 0) {
    throw std::runtime_error("openssl req failed (is the openssl CLI installed?): " + command);
  }
  return files;
}

void Cluster::use_tls() {
  if (port_ != 0) throw std::logic_error("use_tls() must come before the first start_server()");
  tls_ = make_self_signed_certificate(work_, "server");
}

Cluster::Cluster(const std::string& test_name)
    : work_(fs::path(SHEARFLOW_TEST_WORK_DIR) / test_name) {
  fs::remove_all(work_);
  fs::create_directories(work_);
}

Cluster::~Cluster() {
  // Workers first, so none of them retries against a dead server for long.
  for (auto& process : workers_) process->signal(SIGKILL);
  workers_.clear();
  server_.reset();
}

void Cluster::start_server(const std::vector<std::string>& extra_flags) {
  if (server_ && server_->running()) throw std::logic_error("server already running");
  if (port_ == 0) {
    port_ = free_loopback_port();
    url_ = (tls_.certificate.empty() ? "http://127.0.0.1:" : "https://127.0.0.1:") +
           std::to_string(port_);
  }
  std::vector<std::string> argv = {binary("shearflow-server"), "--db", db().string(), "--listen",
                                   "127.0.0.1:" + std::to_string(port_)};
  if (!tls_.certificate.empty()) {
    argv.insert(argv.end(),
                {"--tls-cert", tls_.certificate.string(), "--tls-key", tls_.key.string()});
  }
  argv.insert(argv.end(), extra_flags.begin(), extra_flags.end());
  ++server_starts_;
  server_ = std::make_unique<ChildProcess>(
      argv,
      std::map<std::string, std::string>{{"SHEARFLOW_ADMIN_TOKEN", kAdminToken},
                                         {"SHEARFLOW_WORKER_TOKEN", kWorkerToken}},
      work_ / ("server-" + std::to_string(server_starts_) + ".log"));
  auto client = anonymous();
  client.set_timeouts(0.5, 2.0);
  const bool healthy = wait_until([&] { return client.get("/healthz").status == 200; }, 20.0);
  if (!healthy) {
    throw std::runtime_error("server did not become healthy: " + log_tail(*server_));
  }
}

ChildProcess& Cluster::start_worker(const std::string& name,
                                    const std::vector<std::string>& extra_flags) {
  std::vector<std::string> argv = {binary("shearflow-worker"), "--server", url_, "--spool",
                                   spool_of(name).string(),    "--name",   name};
  if (!tls_.certificate.empty()) argv.insert(argv.end(), {"--ca-cert", tls_.certificate.string()});
  argv.insert(argv.end(), extra_flags.begin(), extra_flags.end());
  workers_.push_back(std::make_unique<ChildProcess>(
      argv, std::map<std::string, std::string>{{"SHEARFLOW_WORKER_TOKEN", kWorkerToken}},
      work_ / ("worker-" + name + ".log")));
  return *workers_.back();
}

json Cluster::get(const std::string& path) const {
  auto response = anonymous().get(path);
  if (response.status != 200) {
    throw std::runtime_error("GET " + path + ": " + std::to_string(response.status) + " " +
                             response.body);
  }
  return json::parse(response.body);
}

json Cluster::submit(const json& sweep) const {
  auto response = admin().post_json("/api/v1/sweeps", sweep.dump());
  if (!response.ok()) {
    throw std::runtime_error("submit: " + std::to_string(response.status) + " " + response.body);
  }
  return json::parse(response.body);
}

std::vector<json> Cluster::jobs() const {
  const json answer = get("/api/v1/jobs");
  return answer.at("jobs").get<std::vector<json>>();
}

std::vector<json> Cluster::samples(const std::string& job_id) const {
  const json answer = get("/api/v1/jobs/" + job_id + "/samples");
  return answer.at("samples").get<std::vector<json>>();
}

std::vector<std::string> Cluster::event_types(const std::string& job_id) const {
  std::vector<std::string> types;
  const json answer = get("/api/v1/jobs/" + job_id + "/events");  // outlives the loop
  for (const json& event : answer.at("events")) {
    types.push_back(event.at("type").get<std::string>());
  }
  return types;
}

std::vector<json> Cluster::reference_samples(const json& spec, const std::string& name) const {
  const fs::path directory = work_ / ("reference-" + name);
  fs::create_directories(directory);
  const fs::path spec_file = directory / "spec.json";
  std::ofstream(spec_file) << spec.dump(2);
  ChildProcess run({binary("shearflow"), "run", "--spec", spec_file.string(), "--out",
                    (directory / "out").string()},
                   {}, directory / "run.log");
  const auto status = run.wait(300.0);
  if (status != 0) {
    throw std::runtime_error("shearflow run failed: " + log_tail(run));
  }
  std::vector<json> samples;
  std::ifstream in(directory / "out" / "samples.jsonl");
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) samples.push_back(json::parse(line));
  }
  return samples;
}

std::string Cluster::dump_tables(const fs::path& db, const std::vector<std::string>& tables) const {
  std::ostringstream sql;
  sql << ".mode quote\n";
  for (const std::string& table : tables) {
    // ORDER BY the key columns: row order independent of how the rows were written.
    sql << "SELECT '" << table << "';\n";
    sql << "SELECT * FROM " << table << " ORDER BY 1, 2;\n";
  }
  const fs::path script = work_ / "dump.sql";
  std::ofstream(script) << sql.str();
  const std::string command = "sqlite3 -bail '" + db.string() + "' < '" + script.string() + "'";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run sqlite3");
  std::string output;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
    output.append(buffer, n);
  const int status = ::pclose(pipe);
  if (status != 0)
    throw std::runtime_error("sqlite3 failed (is the sqlite3 CLI installed?): " + output);
  return output;
}

std::string Cluster::log_tail(const ChildProcess& process) const {
  const std::string text = process.log();
  return text.size() > 4000 ? "..." + text.substr(text.size() - 4000) : text;
}

}  // namespace shearflow::testing
