// The real server's boundary: where it listens, and that tokens never reach its logs.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>

#include "fault_support.hpp"

namespace shearflow::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(Boundary, ANonLoopbackAddressNeedsAllowRemote) {
  Cluster cluster(current_test_name());
  const int port = free_loopback_port();
  const std::map<std::string, std::string> tokens = {
      {"SHEARFLOW_ADMIN_TOKEN", Cluster::kAdminToken},
      {"SHEARFLOW_WORKER_TOKEN", Cluster::kWorkerToken}};
  for (const std::string address : {"0.0.0.0", "::", "192.0.2.1"}) {
    ChildProcess refused({binary("shearflow-server"), "--db", (cluster.work() / "a.db").string(),
                          "--listen", address + ":" + std::to_string(port)},
                         tokens, cluster.work() / ("refused-" + std::to_string(port) + ".log"));
    EXPECT_EQ(refused.wait(20.0), 2) << address;
    EXPECT_NE(refused.log().find("--allow-remote"), std::string::npos) << refused.log();
  }
  // Asked for explicitly, it binds every interface.
  ChildProcess remote({binary("shearflow-server"), "--db", (cluster.work() / "b.db").string(),
                       "--listen", "0.0.0.0:" + std::to_string(port), "--allow-remote"},
                      tokens, cluster.work() / "remote.log");
  net::HttpClient client("http://127.0.0.1:" + std::to_string(port));
  client.set_timeouts(0.5, 2.0);
  EXPECT_TRUE(wait_until([&] { return client.get("/healthz").status == 200; }, 20.0))
      << remote.log();
  // Loopback by default.
  ChildProcess local({binary("shearflow-server"), "--db", (cluster.work() / "c.db").string(),
                      "--listen", "127.0.0.1:0"},
                     tokens, cluster.work() / "local.log");
  EXPECT_TRUE(wait_until(
      [&] { return local.log().find("listening on http://127.0.0.1:") != std::string::npos; },
      20.0))
      << local.log();
}

TEST(Boundary, TokensNeverReachTheLogs) {
  Cluster cluster(current_test_name());
  const fs::path reader_file = cluster.work() / "read.token";
  std::ofstream(reader_file) << "read-token-7e1f\n";
  cluster.start_server({"--read-token-file", reader_file.string()});
  const std::string guess = "guessed-token-5a5a";
  net::HttpClient guesser(cluster.url(), guess);
  EXPECT_EQ(guesser.post_json("/api/v1/sweeps", "{}").status, 401);
  EXPECT_EQ(guesser.get("/api/v1/status").status, 401);
  EXPECT_EQ(cluster.anonymous().get("/api/v1/jobs").status, 401);
  EXPECT_EQ(net::HttpClient(cluster.url(), "read-token-7e1f").get("/api/v1/jobs").status, 200);
  EXPECT_EQ(cluster.worker_client().post_json("/api/v1/sweeps", "{}").status, 403);
  EXPECT_EQ(cluster.admin().post_json("/api/v1/sweeps", "{not json").status, 400);
  // A failing worker logs its refusals too.
  ChildProcess& worker = cluster.start_worker("w", {"--once"});
  EXPECT_EQ(worker.wait(30.0), 0) << worker.log();
  cluster.server().signal(SIGTERM);
  ASSERT_EQ(cluster.server().wait(15.0), 0);
  const std::string logs = cluster.server().log() + worker.log();
  for (const std::string& secret :
       {std::string(Cluster::kAdminToken), std::string(Cluster::kWorkerToken), guess,
        std::string("read-token-7e1f")}) {
    EXPECT_EQ(logs.find(secret), std::string::npos) << "a token in the logs: " << secret;
  }
}

}  // namespace
}  // namespace shearflow::testing
