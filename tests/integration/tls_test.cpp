// HTTPS between hosts: the real server with --tls-cert/--tls-key, the real worker and
// CLI with --ca-cert, certificates made by the test with the openssl CLI.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>

#include "fault_support.hpp"

namespace shearflow::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::map<std::string, std::string> kTokens = {
    {"SHEARFLOW_ADMIN_TOKEN", Cluster::kAdminToken},
    {"SHEARFLOW_WORKER_TOKEN", Cluster::kWorkerToken}};

// The message of the transport error that `request` throws ("" if it got an answer).
template <class Request>
std::string transport_failure(Request request) {
  try {
    request();
  } catch (const net::HttpTransportError& error) {
    return error.what();
  }
  return "";
}

// Runs the `shearflow` CLI to its end; its exit status and its output.
std::pair<int, std::string> run_cli(const Cluster& cluster, const std::string& name,
                                    const std::vector<std::string>& arguments) {
  ChildProcess cli(joined({binary("shearflow")}, arguments),
                   {{"SHEARFLOW_ADMIN_TOKEN", Cluster::kAdminToken}},
                   cluster.work() / (name + ".log"));
  const auto status = cli.wait(60.0);
  return {status.value_or(-1), cli.log()};
}

TEST(Tls, ASweepCompletesOverHttpsWithAWorkerAndTheCli) {
  Cluster cluster(current_test_name());
  cluster.use_tls();
  cluster.start_server();
  ASSERT_EQ(cluster.url().rfind("https://127.0.0.1:", 0), 0u) << cluster.url();
  EXPECT_NE(cluster.server().log().find("listening on https://127.0.0.1:"), std::string::npos)
      << cluster.server().log();

  const fs::path sweep_file = cluster.work() / "sweep.json";
  std::ofstream(sweep_file) << tiny_sweep("over https", {0.364}, 2, 100.0).dump();
  const auto [submitted, submit_log] = run_cli(cluster, "cli-submit",
                                               {"submit", "--server", cluster.url(), "--ca-cert",
                                                cluster.ca_cert().string(), sweep_file.string()});
  ASSERT_EQ(submitted, 0) << submit_log;
  EXPECT_NE(submit_log.find("2 jobs created"), std::string::npos) << submit_log;

  ChildProcess& worker = cluster.start_worker("w", {"--upload-interval", "0.2"});
  ASSERT_TRUE(wait_until(
      [&] {
        const auto jobs = cluster.jobs();
        return std::all_of(jobs.begin(), jobs.end(),
                           [](const json& job) { return job.at("state") == "completed"; });
      },
      120.0))
      << cluster.log_tail(worker);
  for (const json& job : cluster.jobs()) {
    EXPECT_EQ(cluster.samples(job.at("id")).size(), job.at("samples_expected").get<std::size_t>());
  }
  const auto [status, status_log] =
      run_cli(cluster, "cli-status",
              {"status", "--server", cluster.url(), "--ca-cert", cluster.ca_cert().string()});
  EXPECT_EQ(status, 0) << status_log;
  EXPECT_NE(status_log.find("2 jobs: 0 queued, 0 running, 2 completed"), std::string::npos)
      << status_log;

  // A wrong token is refused over TLS as over plain HTTP; no token reaches a log.
  const std::string guess = "guessed-token-9c9c";
  EXPECT_EQ(cluster.client_with(guess).post_json("/api/v1/sweeps", "{}").status, 401);
  worker.signal(SIGTERM);
  EXPECT_EQ(worker.wait(30.0), 0) << worker.log();
  cluster.server().signal(SIGTERM);
  ASSERT_EQ(cluster.server().wait(15.0), 0);
  const std::string logs = cluster.server().log() + worker.log() + submit_log + status_log;
  for (const std::string& secret :
       {std::string(Cluster::kAdminToken), std::string(Cluster::kWorkerToken), guess}) {
    EXPECT_EQ(logs.find(secret), std::string::npos) << "a token in the logs: " << secret;
  }
}

TEST(Tls, AClientThatDoesNotTrustTheCertificateIsRefusedAndPlainHttpGetsNoAnswer) {
  Cluster cluster(current_test_name());
  cluster.use_tls();
  cluster.start_server();
  const CertificateFiles other = make_self_signed_certificate(cluster.work(), "other");

  net::HttpClient wrong_ca(cluster.url(), Cluster::kAdminToken, other.certificate.string());
  const std::string refused = transport_failure([&] { wrong_ca.get("/api/v1/status"); });
  EXPECT_NE(refused.find("TLS certificate was not accepted"), std::string::npos) << refused;
  // The system's trust store does not hold the test's certificate either.
  net::HttpClient system_store(cluster.url(), Cluster::kAdminToken);
  EXPECT_NE(transport_failure([&] { system_store.get("/healthz"); }), "");

  const auto [cli_status, cli_log] =
      run_cli(cluster, "cli-wrong-ca",
              {"status", "--server", cluster.url(), "--ca-cert", other.certificate.string()});
  EXPECT_EQ(cli_status, 1) << cli_log;
  EXPECT_NE(cli_log.find("TLS certificate was not accepted"), std::string::npos) << cli_log;

  // Plain HTTP on the TLS port: the handshake fails, no HTTP answer comes back.
  const std::string port = cluster.url().substr(cluster.url().rfind(':') + 1);
  net::HttpClient plain("http://127.0.0.1:" + port, Cluster::kAdminToken);
  plain.set_timeouts(2.0, 5.0);
  EXPECT_NE(transport_failure([&] { plain.get("/healthz"); }), "");
  EXPECT_NE(transport_failure([&] { plain.post_json("/api/v1/sweeps", "{}"); }), "");

  // A trusted certificate that names another host is refused too.
  const CertificateFiles elsewhere =
      make_self_signed_certificate(cluster.work(), "elsewhere", "DNS:elsewhere.example");
  const int elsewhere_port = free_loopback_port();
  ChildProcess elsewhere_server(
      {binary("shearflow-server"), "--db", (cluster.work() / "elsewhere.db").string(), "--listen",
       "127.0.0.1:" + std::to_string(elsewhere_port), "--tls-cert", elsewhere.certificate.string(),
       "--tls-key", elsewhere.key.string()},
      kTokens, cluster.work() / "elsewhere.log");
  ASSERT_TRUE(wait_until(
      [&] { return elsewhere_server.log().find("listening on https://") != std::string::npos; },
      20.0))
      << elsewhere_server.log();
  net::HttpClient misnamed("https://127.0.0.1:" + std::to_string(elsewhere_port), "",
                           elsewhere.certificate.string());
  const std::string misnamed_refusal = transport_failure([&] { misnamed.get("/healthz"); });
  EXPECT_NE(misnamed_refusal.find("not accepted (it does not name this host)"), std::string::npos)
      << misnamed_refusal;

  // The server served on: a client that trusts its CA is answered.
  EXPECT_EQ(cluster.anonymous().get("/healthz").status, 200);
  EXPECT_EQ(cluster.server().log().find(Cluster::kAdminToken), std::string::npos);
}

TEST(Tls, BadCertificateOrKeyFilesStopTheServerNamingTheFlagAndTheFile) {
  Cluster cluster(current_test_name());
  const CertificateFiles good = make_self_signed_certificate(cluster.work(), "good");
  const CertificateFiles other = make_self_signed_certificate(cluster.work(), "other");
  const std::string missing = (cluster.work() / "missing.pem").string();
  const fs::path encrypted = cluster.work() / "encrypted.key";
  const std::string encrypt = "openssl pkey -in '" + good.key.string() +
                              "' -aes256 -passout pass:secret -out '" + encrypted.string() +
                              "' 2>&1";
  ASSERT_EQ(std::system(encrypt.c_str()), 0) << encrypt;
  const fs::path garbage = cluster.work() / "garbage.pem";
  std::ofstream(garbage)
      << "-----BEGIN CERTIFICATE-----\nnot base64 at all\n-----END CERTIFICATE-----\n";
  struct Case {
    std::vector<std::string> flags;
    std::vector<std::string> expected;  // in the log
  };
  const std::vector<Case> cases = {
      {{"--tls-cert", missing, "--tls-key", good.key.string()},
       {"--tls-cert '" + missing + "': no such file"}},
      {{"--tls-cert", good.certificate.string(), "--tls-key", missing},
       {"--tls-key '" + missing + "': no such file"}},
      {{"--tls-cert", garbage.string(), "--tls-key", good.key.string()},
       {"--tls-cert '" + garbage.string() + "': not a PEM certificate"}},
      {{"--tls-cert", good.certificate.string(), "--tls-key", good.certificate.string()},
       {"--tls-key '" + good.certificate.string() + "': not an unencrypted PEM private key"}},
      {{"--tls-cert", good.certificate.string(), "--tls-key", encrypted.string()},
       {"--tls-key '" + encrypted.string() + "': not an unencrypted PEM private key"}},
      {{"--tls-cert", good.certificate.string(), "--tls-key", other.key.string()},
       {"--tls-key '" + other.key.string() + "' does not belong to the certificate --tls-cert '" +
        good.certificate.string() + "'"}},
      {{"--tls-cert", good.certificate.string()}, {"--tls-cert needs --tls-key FILE too"}},
  };
  const int port = free_loopback_port();
  int index = 0;
  for (const Case& bad : cases) {
    const fs::path db = cluster.work() / ("bad-" + std::to_string(index) + ".db");
    ChildProcess server(joined({binary("shearflow-server"), "--db", db.string(), "--listen",
                                "127.0.0.1:" + std::to_string(port)},
                               bad.flags),
                        kTokens, cluster.work() / ("bad-" + std::to_string(index++) + ".log"));
    EXPECT_EQ(server.wait(20.0), 2) << server.log();
    for (const std::string& text : bad.expected) {
      EXPECT_NE(server.log().find(text), std::string::npos) << "expected: " << text << "\n"
                                                            << server.log();
    }
    EXPECT_EQ(server.log().find("listening"), std::string::npos) << server.log();
    EXPECT_FALSE(fs::exists(db)) << "the server opened its database: " << server.log();
  }
}

// Runs a shell command of the openssl CLI; fails the test if it fails.
void openssl(const std::string& arguments) {
  const std::string command = "openssl " + arguments + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

TEST(Tls, ACertificateSignedByAPrivateCaIsTrustedThroughTheCa) {
  Cluster cluster(current_test_name());
  const std::string dir = cluster.work().string() + "/";
  const CertificateFiles ca = make_self_signed_certificate(cluster.work(), "lab-ca", "DNS:lab-ca");
  openssl("req -new -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -subj /CN=node -keyout '" +
          dir + "node.key' -out '" + dir + "node.csr'");
  std::ofstream(dir + "node.ext") << "subjectAltName=DNS:localhost,IP:127.0.0.1\n";
  openssl("x509 -req -in '" + dir + "node.csr' -CA '" + ca.certificate.string() + "' -CAkey '" +
          ca.key.string() + "' -CAcreateserial -days 2 -extfile '" + dir + "node.ext' -out '" +
          dir + "node.crt'");
  {  // The server's certificate, then the CA's: the chain it presents.
    std::ifstream node(dir + "node.crt"), authority(ca.certificate);
    std::ofstream(dir + "chain.crt") << node.rdbuf() << authority.rdbuf();
  }
  const int port = free_loopback_port();
  ChildProcess server({binary("shearflow-server"), "--db", dir + "a.db", "--listen",
                       "127.0.0.1:" + std::to_string(port), "--tls-cert", dir + "chain.crt",
                       "--tls-key", dir + "node.key"},
                      kTokens, cluster.work() / "server.log");
  ASSERT_TRUE(wait_until(
      [&] { return server.log().find("listening on https://") != std::string::npos; }, 20.0))
      << server.log();
  net::HttpClient through_ca("https://127.0.0.1:" + std::to_string(port), "",
                             ca.certificate.string());
  EXPECT_EQ(through_ca.get("/healthz").status, 200);
  // Trusting the node's certificate alone is not enough: the chain must end in a trusted root.
  net::HttpClient leaf_only("https://127.0.0.1:" + std::to_string(port), "", dir + "node.crt");
  const std::string refused = transport_failure([&] { leaf_only.get("/healthz"); });
  EXPECT_NE(refused.find("not accepted"), std::string::npos) << refused;
}

TEST(Tls, AnExpiredCertificateStartsWithAWarningAndClientsRefuseIt) {
  Cluster cluster(current_test_name());
  const CertificateFiles fresh = make_self_signed_certificate(cluster.work(), "fresh");
  // The same key and names, re-signed to end a day before it begins.
  const fs::path expired = cluster.work() / "expired.crt";
  const std::string command = "openssl x509 -in '" + fresh.certificate.string() + "' -key '" +
                              fresh.key.string() + "' -days -1 -out '" + expired.string() +
                              "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const int port = free_loopback_port();
  ChildProcess server({binary("shearflow-server"), "--db", (cluster.work() / "a.db").string(),
                       "--listen", "127.0.0.1:" + std::to_string(port), "--tls-cert",
                       expired.string(), "--tls-key", fresh.key.string()},
                      kTokens, cluster.work() / "server.log");
  ASSERT_TRUE(wait_until(
      [&] { return server.log().find("listening on https://") != std::string::npos; }, 20.0))
      << server.log();
  EXPECT_NE(server.log().find("warning: the certificate --tls-cert '" + expired.string() +
                              "' has expired"),
            std::string::npos)
      << server.log();
  net::HttpClient client("https://127.0.0.1:" + std::to_string(port), "", expired.string());
  const std::string refused = transport_failure([&] { client.get("/healthz"); });
  EXPECT_NE(refused.find("not accepted (certificate has expired)"), std::string::npos) << refused;
}

TEST(Tls, AllowRemoteWithoutTlsWarnsThatTokensCrossInClearText) {
  Cluster cluster(current_test_name());
  const int port = free_loopback_port();
  ChildProcess plain({binary("shearflow-server"), "--db", (cluster.work() / "a.db").string(),
                      "--listen", "0.0.0.0:" + std::to_string(port), "--allow-remote"},
                     kTokens, cluster.work() / "plain.log");
  ASSERT_TRUE(wait_until(
      [&] { return plain.log().find("listening on http://") != std::string::npos; }, 20.0))
      << plain.log();
  EXPECT_NE(plain.log().find("WARNING: --allow-remote without --tls-cert/--tls-key"),
            std::string::npos)
      << plain.log();
  EXPECT_NE(plain.log().find("in clear text"), std::string::npos) << plain.log();
  plain.signal(SIGTERM);
  ASSERT_EQ(plain.wait(15.0), 0);

  const CertificateFiles files = make_self_signed_certificate(cluster.work(), "node");
  ChildProcess secure({binary("shearflow-server"), "--db", (cluster.work() / "b.db").string(),
                       "--listen", "0.0.0.0:" + std::to_string(port), "--allow-remote",
                       "--tls-cert", files.certificate.string(), "--tls-key", files.key.string()},
                      kTokens, cluster.work() / "secure.log");
  ASSERT_TRUE(wait_until(
      [&] { return secure.log().find("listening on https://") != std::string::npos; }, 20.0))
      << secure.log();
  EXPECT_EQ(secure.log().find("WARNING"), std::string::npos) << secure.log();
  net::HttpClient client("https://127.0.0.1:" + std::to_string(port), "",
                         files.certificate.string());
  EXPECT_EQ(client.get("/healthz").status, 200);
}

}  // namespace
}  // namespace shearflow::testing
