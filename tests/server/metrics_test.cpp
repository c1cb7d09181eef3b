#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "http_api.hpp"
#include "progress_meter.hpp"
#include "request_metrics.hpp"
#include "served_store_test.hpp"
#include "server_test_support.hpp"
#include "store.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

// Runs `command`; returns its exit status and what it wrote (stdout and stderr).
std::pair<int, std::string> run_command(const std::string& command) {
  std::string output;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return {-1, "cannot start: " + command};
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

TEST(RouteLabel, NamesTheRouteWithoutItsIds) {
  EXPECT_EQ(route_label("POST", "/api/v1/jobs/abc123/samples", 200),
            "POST /api/v1/jobs/{id}/samples");
  EXPECT_EQ(route_label("GET", "/api/v1/sweeps/s1", 200), "GET /api/v1/sweeps/{id}");
  EXPECT_EQ(route_label("POST", "/api/v1/jobs/retry", 200), "POST /api/v1/jobs/retry");
  EXPECT_EQ(route_label("GET", "/api/v1/tables/tl", 200), "GET /api/v1/tables/tl");
  EXPECT_EQ(route_label("GET", "/metrics", 200), "GET /metrics");
  EXPECT_EQ(route_label("GET", "/index.html", 200), "static");
  EXPECT_EQ(route_label("GET", "/api/v1/tables/made_up", 404), "unmatched");
}

TEST(RequestMetrics, CountsEachDurationInEveryBucketAtOrAboveIt) {
  RequestMetrics metrics;
  metrics.record("GET /healthz", 0.003);
  metrics.record("GET /healthz", 0.3);
  const std::string text = metrics.prometheus_text();
  const std::string name = "shearflow_http_request_duration_seconds";
  EXPECT_NE(text.find(name + "_bucket{route=\"GET /healthz\",le=\"0.001\"} 0\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find(name + "_bucket{route=\"GET /healthz\",le=\"0.005\"} 1\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find(name + "_bucket{route=\"GET /healthz\",le=\"0.5\"} 2\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find(name + "_count{route=\"GET /healthz\"} 2\n"), std::string::npos) << text;
}

class MetricsTest : public testing::ServedStoreTest {
 protected:
  void SetUp() override { start(); }
};

TEST_F(MetricsTest, ServesRouteDurationsAndBatchSizesThatPromtoolAccepts) {
  ASSERT_EQ(testing::raw_http(port, "POST", "/api/v1/sweeps", testing::small_sweep().dump(),
                              testing::bearer("admin-secret"))
                .status,
            201);
  ASSERT_EQ(testing::raw_http(port, "POST", "/api/v1/leases", R"({"worker":"w"})",
                              testing::bearer("worker-secret"))
                .status,
            200);
  ASSERT_EQ(testing::raw_http(port, "GET", "/api/v1/jobs").status, 200);
  ASSERT_EQ(testing::raw_http(port, "GET", "/api/v1/nothing").status, 404);
  const auto metrics = testing::raw_http(port, "GET", "/metrics");
  ASSERT_EQ(metrics.status, 200);
  const std::string& text = metrics.body;
  EXPECT_NE(text.find("# TYPE shearflow_http_request_duration_seconds histogram"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("shearflow_http_request_duration_seconds_count{route=\"POST "
                      "/api/v1/leases\"} 1\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("shearflow_http_request_duration_seconds_count{route=\"unmatched\"} 1\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("# TYPE shearflow_group_commit_batch_size histogram"), std::string::npos)
      << text;
  // The submit and the lease: two commands, in one or two batches.
  EXPECT_NE(text.find("shearflow_group_commit_batch_size_sum 2\n"), std::string::npos) << text;

  // Prometheus' own linter (Debian package prometheus; scripts/setup.sh installs it).
  if (run_command("command -v promtool").first != 0) {
    GTEST_SKIP() << "promtool is not installed (apt-get install prometheus)";
  }
  const std::string path = file.path() + ".metrics.txt";
  std::ofstream(path) << text;
  const auto [status, output] = run_command("promtool check metrics < " + path);
  std::remove(path.c_str());
  EXPECT_EQ(status, 0) << output << "\n" << text;
}

}  // namespace
}  // namespace shearflow
