#include "http_api.hpp"

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "progress_meter.hpp"
#include "served_store_test.hpp"
#include "server_test_support.hpp"
#include "spec.hpp"
#include "store.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

using HttpReply = testing::RawHttpReply;

// One request on its own loopback connection (tests/server/raw_http_client.hpp), with
// the bearer token when one is given.
HttpReply http(int port, const std::string& method, const std::string& target,
               const std::string& body = "", const std::string& token = "") {
  return testing::raw_http(port, method, target, body, token.empty() ? "" : testing::bearer(token));
}

class HttpApiTest : public testing::ServedStoreTest {
 protected:
  void SetUp() override { start(); }
  HttpReply admin(const std::string& method, const std::string& target, const json& body) {
    return http(port, method, target, body.dump(), "admin-secret");
  }
  HttpReply worker(const std::string& method, const std::string& target, const json& body) {
    return http(port, method, target, body.dump(), "worker-secret");
  }
};

void expect_error_shape(const HttpReply& reply, int status, const std::string& code) {
  EXPECT_EQ(reply.status, status) << reply.body;
  const json body = reply.json_body();
  ASSERT_TRUE(body.contains("error")) << reply.body;
  EXPECT_EQ(body["error"]["code"], code) << reply.body;
  EXPECT_FALSE(body["error"]["message"].get<std::string>().empty());
}

TEST_F(HttpApiTest, ASecondServerOnTheSamePortIsRefused) {
  HttpApi second(*store, meter, TokenAuth("admin-secret", "worker-secret"));
  try {
    second.bind("127.0.0.1", port);
    FAIL() << "a second server bound port " << port;
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(std::to_string(port)), std::string::npos)
        << error.what();
  }
  EXPECT_EQ(http(port, "GET", "/healthz").status, 200);
}

TEST_F(HttpApiTest, HealthAndMetricsAreOpen) {
  const HttpReply health = http(port, "GET", "/healthz");
  EXPECT_EQ(health.status, 200);
  EXPECT_EQ(health.json_body()["status"], "ok");
  const HttpReply metrics = http(port, "GET", "/metrics");
  EXPECT_EQ(metrics.status, 200);
  EXPECT_NE(metrics.body.find("shearflow_jobs{state=\"queued\"} 0"), std::string::npos)
      << metrics.body;
}

TEST_F(HttpApiTest, SpecFieldsServeTheDefaultsOfTheSpec) {
  const HttpReply reply = http(port, "GET", "/api/v1/spec/fields");
  ASSERT_EQ(reply.status, 200) << reply.body;
  const json fields = reply.json_body().at("fields");
  std::map<std::string, json> by_key;
  for (const auto& field : fields) by_key[field.at("key").get<std::string>()] = field;
  const ExperimentSpec defaults;
  EXPECT_EQ(by_key.at("b_n").at("default"), defaults.b_n);
  EXPECT_EQ(by_key.at("L_y").at("default"), defaults.L_y);
  EXPECT_EQ(by_key.at("phi").at("default"), nullptr);  // required
  EXPECT_TRUE(by_key.at("phi").at("required").get<bool>());
  EXPECT_EQ(by_key.at("seed").at("kind"), "integer");
  EXPECT_FALSE(by_key.at("t_end").at("trajectory").get<bool>());
  EXPECT_EQ(by_key.at("vibrated_wall").at("words"), json::array({"none", "top", "bottom"}));
  EXPECT_EQ(by_key.at("protocol").at("default"), "shear");
}

TEST_F(HttpApiTest, WritesNeedTheRightToken) {
  const std::string body = testing::small_sweep().dump();
  expect_error_shape(http(port, "POST", "/api/v1/sweeps", body), 401, "unauthorized");
  expect_error_shape(http(port, "POST", "/api/v1/sweeps", body, "guess"), 401, "unauthorized");
  expect_error_shape(http(port, "POST", "/api/v1/sweeps", body, "worker-secret"), 403, "forbidden");
  expect_error_shape(http(port, "POST", "/api/v1/leases", R"({"worker":"w"})", "admin-secret"), 403,
                     "forbidden");
  EXPECT_EQ(store->counters().events, 0);
}

TEST_F(HttpApiTest, SubmitsASweepOnceAndReportsCounts) {
  const HttpReply first = admin("POST", "/api/v1/sweeps", testing::small_sweep());
  EXPECT_EQ(first.status, 201) << first.body;
  EXPECT_EQ(first.json_body()["created"], 4);
  const HttpReply again = admin("POST", "/api/v1/sweeps", testing::small_sweep());
  EXPECT_EQ(again.status, 200);
  EXPECT_EQ(again.json_body()["created"], 0);
  EXPECT_EQ(again.json_body()["existing"], 4);

  const std::string sweep_id = first.json_body()["sweep_id"];
  const HttpReply sweep = http(port, "GET", "/api/v1/sweeps/" + sweep_id);
  EXPECT_EQ(sweep.json_body()["jobs_total"], 4);
  const HttpReply jobs = http(port, "GET", "/api/v1/jobs?sweep=" + sweep_id + "&state=queued");
  EXPECT_EQ(jobs.json_body()["jobs"].size(), 4u);
  EXPECT_EQ(http(port, "GET", "/api/v1/sweeps").json_body()["sweeps"].size(), 1u);
}

TEST_F(HttpApiTest, BadInputGets400NamingTheField) {
  json bad = testing::small_sweep();
  bad["grid"]["colour"] = {1};
  const HttpReply reply = admin("POST", "/api/v1/sweeps", bad);
  expect_error_shape(reply, 400, "bad_request");
  EXPECT_NE(reply.body.find("colour"), std::string::npos);
  expect_error_shape(http(port, "POST", "/api/v1/sweeps", "{not json", "admin-secret"), 400,
                     "bad_request");
  expect_error_shape(http(port, "GET", "/api/v1/jobs?state=sleeping"), 400, "bad_request");
  expect_error_shape(http(port, "GET", "/api/v1/jobs/0123456789abcdef"), 404, "not_found");
  expect_error_shape(http(port, "GET", "/api/v1/nothing"), 404, "not_found");
}

TEST_F(HttpApiTest, LeaseUploadCompleteAndStaleAttempt409) {
  EXPECT_EQ(worker("POST", "/api/v1/leases", {{"worker", "w:1"}}).status, 204);
  admin("POST", "/api/v1/sweeps", testing::small_sweep());
  const HttpReply lease = worker("POST", "/api/v1/leases", {{"worker", "w:1"}});
  ASSERT_EQ(lease.status, 200) << lease.body;
  const std::string job = lease.json_body()["job_id"];
  EXPECT_EQ(lease.json_body()["attempt"], 1);
  EXPECT_TRUE(lease.json_body()["checkpoint"].is_null());
  const std::string base = "/api/v1/jobs/" + job;

  const HttpReply beat =
      worker("POST", base + "/heartbeat", {{"attempt", 1}, {"step", 25}, {"time", 0.25}});
  EXPECT_EQ(beat.status, 200) << beat.body;
  const json samples = {{"attempt", 1}, {"samples", testing::fake_samples(0, 4)}};
  EXPECT_EQ(worker("POST", base + "/samples", samples).json_body()["stored"], 4);
  EXPECT_EQ(worker("POST", base + "/samples", samples).json_body()["duplicates"], 4);

  expect_error_shape(worker("POST", base + "/complete", {{"attempt", 2}}), 409, "stale_attempt");
  expect_error_shape(worker("POST", base + "/complete", {}), 400, "bad_request");
  EXPECT_EQ(worker("POST", base + "/complete", {{"attempt", 1}}).status, 200);
  EXPECT_EQ(http(port, "GET", base).json_body()["state"], "completed");
  EXPECT_EQ(http(port, "GET", base + "/samples").json_body()["samples"].size(), 4u);
  EXPECT_EQ(http(port, "GET", base + "/samples?from=2").json_body()["samples"].size(), 2u);
  const json events = http(port, "GET", base + "/events").json_body()["events"];
  EXPECT_EQ(events.front()["type"], "job_created");
  EXPECT_EQ(events.back()["type"], "job_completed");
  expect_error_shape(http(port, "GET", base + "/checkpoint"), 404, "not_found");

  const json status = http(port, "GET", "/api/v1/status").json_body();
  EXPECT_EQ(status["jobs_by_state"]["completed"], 1);
  EXPECT_EQ(status["jobs_by_state"]["queued"], 3);
  EXPECT_EQ(status["sweeps"].size(), 1u);
  EXPECT_EQ(status["jobs"].size(), 4u);
}

TEST_F(HttpApiTest, CheckpointUploadIsValidated) {
  admin("POST", "/api/v1/sweeps", testing::small_sweep());
  const std::string job = worker("POST", "/api/v1/leases", {{"worker", "w"}}).json_body()["job_id"];
  const HttpReply garbage = http(port, "PUT", "/api/v1/jobs/" + job + "/checkpoint?attempt=1",
                                 "not a checkpoint", "worker-secret");
  expect_error_shape(garbage, 422, "bad_checkpoint");
  expect_error_shape(http(port, "PUT", "/api/v1/jobs/" + job + "/checkpoint", "x", "worker-secret"),
                     400, "bad_request");
}

}  // namespace
}  // namespace shearflow
