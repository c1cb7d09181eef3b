// The HTTP boundary as an attacker or a careless client meets it: token scopes, the
// read token, request size limits, and malformed or inconsistent input. Every refusal
// must carry the error shape, name what is wrong, and write nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "http_api.hpp"
#include "progress_meter.hpp"
#include "served_store_test.hpp"
#include "simulation.hpp"
#include "store.hpp"
#include "store_errors.hpp"
#include "upload_checks.hpp"

namespace shearflow {
namespace {

using nlohmann::json;
using testing::bearer;
using testing::raw_http;
using testing::RawHttpReply;

constexpr const char* kAdmin = "admin-secret-0123";
constexpr const char* kWorker = "worker-secret-4567";
constexpr const char* kReader = "reader-secret-89ab";

class Boundary : public testing::ServedStoreTest {
 protected:
  void start(HttpApiOptions options = {}, std::optional<std::string> read_token = std::nullopt) {
    ServedStoreTest::start(StoreOptions{30.0, 3}, TokenAuth(kAdmin, kWorker, read_token),
                           std::move(options));
  }
  RawHttpReply as(const char* token, const std::string& method, const std::string& target,
                  const std::string& body = "") {
    return raw_http(port, method, target, body, token ? bearer(token) : "");
  }
  // Leases the first job of small_sweep() and returns its id.
  std::string submit_and_lease() {
    EXPECT_EQ(as(kAdmin, "POST", "/api/v1/sweeps", testing::small_sweep().dump()).status, 201);
    const RawHttpReply lease = as(kWorker, "POST", "/api/v1/leases", R"({"worker":"w"})");
    EXPECT_EQ(lease.status, 200) << lease.body;
    return lease.json_body().at("job_id");
  }
  std::int64_t events() { return store->counters().events; }
};

// The status, the error code, and a message that contains `mentions`.
void expect_refusal(const RawHttpReply& reply, int status, const std::string& code,
                    const std::string& mentions = "") {
  EXPECT_EQ(reply.status, status) << reply.body;
  const json body = json::parse(reply.body, nullptr, false);
  ASSERT_TRUE(body.is_object() && body.contains("error")) << reply.body;
  EXPECT_EQ(body["error"]["code"], code) << reply.body;
  EXPECT_NE(body["error"]["message"].get<std::string>().find(mentions), std::string::npos)
      << "message should name '" << mentions << "': " << reply.body;
}

TEST_F(Boundary, AWorkerTokenCannotSubmitOrCancelAndAnAdminTokenCannotLease) {
  start();
  const std::string job = submit_and_lease();
  const std::int64_t before = events();
  const std::string sweep = store->sweeps().front().id;
  expect_refusal(as(kWorker, "POST", "/api/v1/sweeps", testing::small_sweep("other").dump()), 403,
                 "forbidden", "admin");
  expect_refusal(as(kWorker, "POST", "/api/v1/sweeps/" + sweep + "/cancel", "{}"), 403,
                 "forbidden");
  expect_refusal(as(kWorker, "POST", "/api/v1/jobs/" + job + "/cancel", "{}"), 403, "forbidden");
  expect_refusal(as(kAdmin, "POST", "/api/v1/leases", R"({"worker":"w"})"), 403, "forbidden",
                 "worker");
  expect_refusal(as(kAdmin, "POST", "/api/v1/jobs/" + job + "/heartbeat",
                    R"({"attempt":1,"step":1,"time":0.01})"),
                 403, "forbidden");
  EXPECT_EQ(events(), before) << "a refused request wrote an event";
}

TEST_F(Boundary, APostWithoutContentLengthIs411NamingTheHeaderNotAMissingRoute) {
  start();
  const std::string job = submit_and_lease();
  const std::int64_t before = events();
  // curl -X POST without -d sends neither Content-Length nor Transfer-Encoding.
  expect_refusal(testing::raw_http_bytes(port, "POST /api/v1/jobs/" + job +
                                                   "/cancel HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                                   "Connection: close\r\nAuthorization: " +
                                                   bearer(kAdmin) + "\r\n\r\n"),
                 411, "length_required", "Content-Length");
  EXPECT_EQ(events(), before) << "the refused cancel wrote an event";
  EXPECT_EQ(as(kAdmin, "POST", "/api/v1/jobs/" + job + "/cancel", "").status, 200)
      << "an empty body with its Content-Length: 0 is a cancel without a reason";
}

TEST_F(Boundary, AMissingMalformedOrWrongTokenIs401) {
  start();
  const std::string body = testing::small_sweep().dump();
  expect_refusal(raw_http(port, "POST", "/api/v1/sweeps", body), 401, "unauthorized", "missing");
  for (const std::string& header :
       {std::string("Bearer"), std::string("Bearer "), std::string("Basic ") + kAdmin,
        std::string(kAdmin), std::string("Bearer ") + kAdmin + "x",
        std::string("Bearer ") + std::string(kAdmin).substr(1), std::string("Bearer  ") + kAdmin}) {
    expect_refusal(raw_http(port, "POST", "/api/v1/sweeps", body, header), 401, "unauthorized");
  }
  // The scheme is case-insensitive (RFC 7235), the token is not.
  EXPECT_EQ(raw_http(port, "POST", "/api/v1/sweeps", body, std::string("bearer ") + kAdmin).status,
            201);
  EXPECT_EQ(
      raw_http(port, "POST", "/api/v1/leases", R"({"worker":"w"})", "Bearer WORKER-SECRET-4567")
          .status,
      401);
}

TEST_F(Boundary, RefusalsNeverEchoATokenBack) {
  start();
  const std::string guess = "guess-f00d-cafe";
  const RawHttpReply wrong = raw_http(port, "POST", "/api/v1/sweeps", "{}", bearer(guess));
  EXPECT_EQ(wrong.body.find(guess), std::string::npos) << wrong.body;
  const RawHttpReply scope = as(kWorker, "POST", "/api/v1/sweeps", "{}");
  EXPECT_EQ(scope.body.find(kWorker), std::string::npos) << scope.body;
  EXPECT_EQ(scope.headers.find(kWorker), std::string::npos) << scope.headers;
}

TEST_F(Boundary, ReadsAreOpenWithoutAReadToken) {
  start();
  EXPECT_EQ(raw_http(port, "GET", "/api/v1/status").status, 200);
  EXPECT_EQ(raw_http(port, "GET", "/metrics").status, 200);
}

TEST_F(Boundary, AReadTokenGuardsEveryReadButTheHealthCheck) {
  start({}, std::string(kReader));
  const std::string job = submit_and_lease();
  for (const std::string& path :
       {std::string("/api/v1/status"), std::string("/api/v1/sweeps"), std::string("/api/v1/jobs"),
        "/api/v1/jobs/" + job, "/api/v1/jobs/" + job + "/samples",
        "/api/v1/jobs/" + job + "/events", "/api/v1/jobs/" + job + "/checkpoint",
        std::string("/api/v1/points"), std::string("/metrics"), std::string("/api/v1/nothing")}) {
    expect_refusal(raw_http(port, "GET", path), 401, "unauthorized");
    expect_refusal(raw_http(port, "GET", path, "", bearer("not-the-reader")), 401, "unauthorized");
  }
  EXPECT_EQ(raw_http(port, "GET", "/healthz").status, 200);
  for (const char* token : {kReader, kAdmin, kWorker}) {
    EXPECT_EQ(as(token, "GET", "/api/v1/status").status, 200) << token;
    EXPECT_EQ(as(token, "GET", "/api/v1/jobs/" + job).status, 200) << token;
  }
  // The read token writes nothing.
  expect_refusal(as(kReader, "POST", "/api/v1/sweeps", testing::small_sweep("x").dump()), 403,
                 "forbidden");
  expect_refusal(as(kReader, "POST", "/api/v1/leases", R"({"worker":"w"})"), 403, "forbidden");
}

TEST_F(Boundary, ABodyOverTheLimitIs413NamingTheLimit) {
  HttpApiOptions options;
  options.limits.max_body_bytes = 4096;
  start(options);
  json sweep = testing::small_sweep();
  sweep["name"] = std::string(150, 'n');
  sweep["base"]["padding"] = std::string(5000, 'x');
  expect_refusal(as(kAdmin, "POST", "/api/v1/sweeps", sweep.dump()), 413, "too_large",
                 "--max-body-bytes");
  EXPECT_EQ(events(), 0);
}

TEST_F(Boundary, ASweepOverTheJobLimitIs413AndCreatesNothing) {
  HttpApiOptions options;
  options.limits.max_jobs_per_sweep = 10;
  start(options);
  json sweep = testing::small_sweep();  // 2 points
  sweep["seeds"] = 6;                   // 12 jobs
  expect_refusal(as(kAdmin, "POST", "/api/v1/sweeps", sweep.dump()), 413, "too_large",
                 "--max-jobs-per-sweep");
  sweep["grid"]["b_n"] = json::array({0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1,
                                      0.11, 0.12, 0.13, 0.14, 0.15, 0.16});
  sweep["grid"]["omega"] = json::array({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15});
  sweep["seeds"] = 100000;  // 2 x 16 x 16 x 1e5 jobs: refused before any expansion
  expect_refusal(as(kAdmin, "POST", "/api/v1/sweeps", sweep.dump()), 413, "too_large");
  EXPECT_EQ(events(), 0);
  sweep = testing::small_sweep();
  sweep["seeds"] = 5;  // 10 jobs: at the limit
  EXPECT_EQ(as(kAdmin, "POST", "/api/v1/sweeps", sweep.dump()).status, 201);
}

TEST_F(Boundary, ASampleBatchOrCheckpointOverItsLimitIs413) {
  HttpApiOptions options;
  options.limits.max_samples_per_batch = 3;
  options.limits.max_checkpoint_bytes = 1000;
  start(options);
  const std::string job = "/api/v1/jobs/" + submit_and_lease();
  expect_refusal(as(kWorker, "POST", job + "/samples",
                    json{{"attempt", 1}, {"samples", testing::fake_samples(0, 4)}}.dump()),
                 413, "too_large", "--max-samples-per-batch");
  expect_refusal(as(kWorker, "PUT", job + "/checkpoint?attempt=1", std::string(1001, 'c')), 413,
                 "too_large", "--max-checkpoint-bytes");
  EXPECT_EQ(as(kWorker, "POST", job + "/samples",
               json{{"attempt", 1}, {"samples", testing::fake_samples(0, 3)}}.dump())
                .status,
            200);
}

// ----------------------------------------------------------------------------------
// Bad input: 400 naming the key and the value, nothing written.

TEST_F(Boundary, BadSweepsAre400NamingTheKeyAndTheValue) {
  start();
  auto refused = [&](const std::string& body, const std::string& mentions) {
    SCOPED_TRACE(body.substr(0, 200));
    expect_refusal(as(kAdmin, "POST", "/api/v1/sweeps", body), 400, "bad_request", mentions);
  };
  auto with = [](const std::function<void(json&)>& change) {
    json sweep = testing::small_sweep();
    change(sweep);
    return sweep.dump();
  };
  refused(with([](json& s) { s["base"]["b_m"] = 0.05; }), "b_m");  // a typo of b_n
  refused(with([](json& s) { s["base"]["phi"] = "0.9"; }), "phi");
  refused(with([](json& s) { s["base"]["phi"] = 1.5; }), "1.5");
  refused(with([](json& s) { s["base"]["dt"] = -0.01; }), "dt");
  refused(with([](json& s) { s["base"]["vibrated_wall"] = "left"; }), "left");
  refused(with([](json& s) { s["base"]["mode"] = 3; }), "mode");
  refused(with([](json& s) { s["grid"]["u"] = json::array(); }), "grid.u");
  refused(with([](json& s) { s["grid"]["u"] = 0.1; }), "grid.u");
  refused(with([](json& s) { s["grid"]["u"] = json::array({0.1, "fast"}); }), "fast");
  refused(with([](json& s) { s["grid"]["b_m"] = json::array({0.1}); }), "b_m");
  refused(with([](json& s) { s["seeds"] = -3; }), "seeds");
  refused(with([](json& s) { s["seeds"] = json::array({1, -2}); }), "-2");
  refused(with([](json& s) { s["seeds"] = 2.5; }), "seeds");
  refused(with([](json& s) { s["seeds"] = json::array(); }), "seeds");
  refused(with([](json& s) { s["name"] = 7; }), "name");
  // Non-finite numbers: JSON has no NaN, and 1e999 (infinite as a double) is refused.
  std::string infinite = testing::small_sweep().dump();
  infinite.replace(infinite.find("\"phi\":0.85"), 10, "\"phi\":1e999");
  refused(infinite, "1e999");
  refused(R"({"name":"x","base":{"phi":NaN,"t_end":1},"seeds":1})", "JSON");
  refused("{\"name\": \"x\", \"base\": {\"phi\": 0.9", "JSON");
  refused("[1, 2]", "object");
  refused("", "");
  EXPECT_EQ(events(), 0);
}

TEST_F(Boundary, GridValuesMayBeStringsLikeTheVibratedWall) {
  start();
  json sweep = testing::small_sweep("vibrated");
  sweep["base"]["omega"] = 0.5;
  sweep["grid"] = {{"vibrated_wall", {"top", "bottom"}}, {"mode", {"velocity"}}};
  const RawHttpReply reply = as(kAdmin, "POST", "/api/v1/sweeps", sweep.dump());
  ASSERT_EQ(reply.status, 201) << reply.body;
  EXPECT_EQ(reply.json_body()["created"], 4);
  std::set<std::string> walls;
  for (const JobRecord& job : store->jobs({})) walls.insert(job.spec.at("vibrated_wall"));
  EXPECT_EQ(walls, (std::set<std::string>{"top", "bottom"}));

  // A grid point that is invalid as a whole names the point.
  json bad = testing::small_sweep("still");
  bad["grid"] = {{"vibrated_wall", {"none", "top"}}};  // omega stays 0
  const RawHttpReply refused = as(kAdmin, "POST", "/api/v1/sweeps", bad.dump());
  expect_refusal(refused, 400, "bad_request", "\"vibrated_wall\":\"top\"");
  EXPECT_NE(refused.body.find("omega"), std::string::npos) << refused.body;
}

// ----------------------------------------------------------------------------------
// Uploads whose content does not fit the job: 422, nothing stored.

class Uploads : public Boundary {
 protected:
  void SetUp() override {
    start();
    job_id = submit_and_lease();
    job = "/api/v1/jobs/" + job_id;
  }
  RawHttpReply upload(const json& samples) {
    return as(kWorker, "POST", job + "/samples", json{{"attempt", 1}, {"samples", samples}}.dump());
  }
  std::uint64_t stored() { return store->job(job_id).samples_stored; }
  std::string job_id, job;
};

TEST_F(Uploads, ASampleWithTheWrongBinCountIs422) {
  json samples = testing::fake_samples(0, 2);
  samples[1]["v_x"].push_back(0.2);
  expect_refusal(upload(samples), 422, "sample_mismatch", "samples[1].v_x has 5 bins");
  samples = testing::fake_samples(0, 1);
  samples[0]["phi"] = json::array();
  expect_refusal(upload(samples), 422, "sample_mismatch", "phi");
  EXPECT_EQ(stored(), 0u);
}

TEST_F(Uploads, ANonFiniteValueIsRefusedAndNothingIsStored) {
  // JSON has no NaN or infinity: 1e400 overflows the parser (400 naming it), and a NaN
  // serialised by a careless client becomes null (a type error, 400).
  std::string body = json{{"attempt", 1}, {"samples", testing::fake_samples(0, 2)}}.dump();
  const std::string stress = "\"shear_stress\":0.001";
  body.replace(body.find(stress), stress.size(), "\"shear_stress\":-1e400");
  expect_refusal(as(kWorker, "POST", job + "/samples", body), 400, "bad_request", "1e400");
  json null_value = testing::fake_samples(0, 1);
  null_value[0]["kinetic_energy"] = nullptr;
  expect_refusal(upload(null_value), 400, "bad_request", "samples[0]");
  EXPECT_EQ(stored(), 0u);
}

TEST(UploadChecks, ANonFiniteValueInASampleIsRefusedNamingIt) {
  // What a client could send were the JSON parser lenient: the check stands behind it.
  const ExperimentSpec spec = spec_from_json(json{{"phi", 0.85},
                                                  {"L_y", 8.0},
                                                  {"aspect", 1.0},
                                                  {"bin_height", 2.0},
                                                  {"t_end", 1.0},
                                                  {"sample_interval", 0.25},
                                                  {"seed", 1}});
  Sample sample = sample_from_json(testing::fake_sample(0));
  EXPECT_NO_THROW(check_sample_fits_job(sample, spec, 0));
  sample.dvy2[2] = std::nan("");
  try {
    check_sample_fits_job(sample, spec, 3);
    FAIL() << "a NaN was accepted";
  } catch (const UnprocessableError& error) {
    EXPECT_EQ(error.code(), "sample_not_finite");
    EXPECT_NE(std::string(error.what()).find("samples[3].dvy2[2] = nan"), std::string::npos)
        << error.what();
  }
  sample = sample_from_json(testing::fake_sample(0));
  sample.strain = -HUGE_VAL;
  EXPECT_THROW(check_sample_fits_job(sample, spec, 0), UnprocessableError);
}

TEST(UploadChecks, Dvy2PhaseIsOptionalButCheckedWhenGiven) {
  const ExperimentSpec spec = spec_from_json(json{{"phi", 0.85},
                                                  {"L_y", 8.0},
                                                  {"aspect", 1.0},
                                                  {"bin_height", 2.0},
                                                  {"t_end", 1.0},
                                                  {"sample_interval", 0.25},
                                                  {"seed", 1}});
  Sample sample = sample_from_json(testing::fake_sample(0));
  ASSERT_TRUE(sample.dvy2_phase.empty());  // as from an engine before dvy2_phase
  EXPECT_NO_THROW(check_sample_fits_job(sample, spec, 0));
  sample.dvy2_phase = sample.dvy2;
  EXPECT_NO_THROW(check_sample_fits_job(sample, spec, 0));
  EXPECT_EQ(sample_from_json(sample_to_json(sample)).dvy2_phase, sample.dvy2);
  sample.dvy2_phase.pop_back();
  try {
    check_sample_fits_job(sample, spec, 1);
    FAIL() << "a short dvy2_phase was accepted";
  } catch (const UnprocessableError& error) {
    EXPECT_EQ(error.code(), "sample_mismatch");
    EXPECT_NE(std::string(error.what()).find("samples[1].dvy2_phase has 3 bins"), std::string::npos)
        << error.what();
  }
}

TEST_F(Uploads, IndicesOutOfOrderOrStepsThatDoNotFitAre422) {
  json samples = testing::fake_samples(0, 3);
  std::swap(samples[1], samples[2]);  // 0, 2, 1: a gap at once
  expect_refusal(upload(samples), 422, "sample_gap", "samples[1].index = 2");
  samples = testing::fake_samples(0, 2);
  samples.push_back(testing::fake_sample(0));  // 0, 1, 0
  expect_refusal(upload(samples), 422, "sample_out_of_order", "samples[2]");
  samples = testing::fake_samples(0, 2);
  samples[1]["step"] = 51;
  expect_refusal(upload(samples), 422, "sample_mismatch", "step 50");
  samples = testing::fake_samples(0, 1);
  samples[0]["index"] = -1;
  expect_refusal(upload(samples), 400, "bad_request", "samples[0]");
  EXPECT_EQ(stored(), 0u);
  EXPECT_EQ(upload(testing::fake_samples(0, 2)).status, 200);
  EXPECT_EQ(stored(), 2u);
}

TEST_F(Uploads, ACorruptedOrForeignCheckpointIs422AndNothingIsStored) {
  const JobRecord record = store->job(job_id);
  const ExperimentSpec spec = spec_from_json(record.spec);
  Simulation simulation(spec);
  json samples = json::array();
  simulation.advance(2 * spec.steps_per_sample(),
                     [&](const Sample& sample) { samples.push_back(sample_to_json(sample)); });
  ASSERT_EQ(upload(samples).status, 200);
  const std::vector<std::uint8_t> good = simulation.checkpoint();
  const std::string target = job + "/checkpoint?attempt=1";
  auto put = [&](const std::vector<std::uint8_t>& bytes) {
    return as(kWorker, "PUT", target, std::string(bytes.begin(), bytes.end()));
  };

  std::vector<std::uint8_t> flipped = good;
  flipped[flipped.size() / 2] ^= 0x01;
  expect_refusal(put(flipped), 422, "bad_checkpoint", "checksum");
  std::vector<std::uint8_t> truncated(good.begin(), good.end() - 9);
  expect_refusal(put(truncated), 422, "bad_checkpoint");
  expect_refusal(put({}), 422, "bad_checkpoint");

  ExperimentSpec other = spec;
  other.seed += 1;
  Simulation foreign(other);
  foreign.advance(2 * other.steps_per_sample(), {});
  expect_refusal(put(foreign.checkpoint()), 422, "checkpoint_mismatch", "seed");
  EXPECT_FALSE(store->job(job_id).checkpoint.has_value());
  EXPECT_FALSE(store->latest_checkpoint(job_id).has_value());

  const RawHttpReply accepted = put(good);
  EXPECT_EQ(accepted.status, 200) << accepted.body;
  EXPECT_EQ(store->latest_checkpoint(job_id), good);
}

}  // namespace
}  // namespace shearflow
