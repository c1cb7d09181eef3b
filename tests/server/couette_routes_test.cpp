// The Couette routes (docs/API.md, "Couette cell") through the real HTTP server:
// synthetic Couette samples with a known profile are uploaded as a worker uploads them,
// and the served means, errors and band widths are checked against the known answer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "http_api.hpp"
#include "json/spec_json.hpp"
#include "progress_meter.hpp"
#include "sample.hpp"
#include "served_store_test.hpp"
#include "server_test_support.hpp"
#include "spec.hpp"
#include "store.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

// The cell: R_1 = 10, R_2 = 25, radial bins 1 wide (15), Omega = 0.01 (ring speed 0.1),
// a sample every 100 time units (0.159 rotations) up to 80.2 rotations.
constexpr double kOmega = 0.01;
constexpr double kR1 = 10.0;
constexpr double kRingSpeed = kOmega * kR1;
constexpr int kBins = 15;
constexpr double kSampleInterval = 100.0;
constexpr std::uint64_t kSamples = 504;
constexpr double kTracerRadius[] = {23.0, 24.0};

json couette_sweep(int seeds) {
  return json{{"name", "couette"},
              {"base",
               {{"geometry", "couette"},
                {"phi", 0.845},
                {"R_1", kR1},
                {"R_2", 25.0},
                {"Omega", kOmega},
                {"bin_height", 1.0},
                {"dt", 0.01},
                {"sample_interval", kSampleInterval},
                {"t_end", kSampleInterval * static_cast<double>(kSamples)}}},
              {"seeds", seeds}};
}

double rotations_at(std::uint64_t index) {
  return kOmega * kSampleInterval * static_cast<double>(index + 1) / (2.0 * std::numbers::pi);
}

// The band's decay length of seed k: 2 + k / 2 (2.5, 3, 3.5, 4 for seeds 1-4).
double decay_length_of(std::int64_t seed) {
  return 2.0 + 0.5 * static_cast<double>(seed);
}

// Seed k's sample: from rotation 20 on, v_theta = Omega R_1 exp(-(r - R_1) / xi_k) at the
// bin centres (before it, plug flow at the ring speed), dv_theta2 = 1e-4 k, doubled from
// rotation 60 on; phi = 0.845; two tracers at radii 23 and 24 at angle 0.2 rotations.
Sample couette_sample(std::int64_t seed, std::uint64_t index, std::uint64_t steps_per_sample) {
  Sample s;
  s.index = index;
  s.step = steps_per_sample * (index + 1);
  s.time = kSampleInterval * static_cast<double>(index + 1);
  s.bin_height = 1.0;
  s.rotations = rotations_at(index);
  for (int b = 0; b < kBins; ++b) {
    const double distance = b + 0.5;
    const bool developed = s.rotations >= 20.0;
    s.v_theta.push_back(developed ? kRingSpeed * std::exp(-distance / decay_length_of(seed))
                                  : kRingSpeed);
    s.v_r.push_back(0.0);
    s.dv_theta2.push_back(1e-4 * static_cast<double>(seed) * (s.rotations >= 60.0 ? 2.0 : 1.0));
    s.phi.push_back(0.845);
  }
  for (double r : kTracerRadius) {
    s.tracers.push_back(r * std::cos(0.2 * s.rotations));
    s.tracers.push_back(r * std::sin(0.2 * s.rotations));
  }
  s.torque_inner = 1e-3;
  s.torque_outer = -1e-3;
  return s;
}

class CouetteRoutesTest : public testing::ServedStoreTest {
 protected:
  void SetUp() override { start(StoreOptions{3600.0, 3}); }

  // Submits the sweep and uploads every job's samples over HTTP as a worker does.
  void run_couette_jobs(int seeds, bool complete) {
    ASSERT_EQ(post("/api/v1/sweeps", couette_sweep(seeds), "admin-secret").status, 201);
    for (;;) {
      const auto lease = post("/api/v1/leases", {{"worker", "w:1"}}, "worker-secret");
      if (lease.status == 204) break;
      ASSERT_EQ(lease.status, 200) << lease.body;
      const json grant = lease.json_body();
      const ExperimentSpec spec = spec_from_json(grant.at("spec"));
      ASSERT_EQ(spec.bin_count(), kBins);
      json samples = json::array();
      for (std::uint64_t i = 0; i < kSamples; ++i) {
        samples.push_back(sample_to_json(couette_sample(spec.seed, i, spec.steps_per_sample())));
      }
      const std::string job = grant.at("job_id");
      const json upload = {{"attempt", grant.at("attempt")}, {"samples", samples}};
      const auto stored = post("/api/v1/jobs/" + job + "/samples", upload, "worker-secret");
      ASSERT_EQ(stored.status, 200) << stored.body;
      if (complete) {
        ASSERT_EQ(post("/api/v1/jobs/" + job + "/complete", {{"attempt", grant.at("attempt")}},
                       "worker-secret")
                      .status,
                  200);
      }
    }
  }
};

const std::string kPoint = "phi=0.845&Omega=0.01&R_1=10&R_2=25&bin_height=1&dt=0.01";

// Mean and standard error over seeds 1..n of f(seed).
template <typename F>
std::pair<double, double> over_seeds(int n, F f) {
  double sum = 0.0, squares = 0.0;
  for (int k = 1; k <= n; ++k) sum += f(k);
  const double mean = sum / n;
  for (int k = 1; k <= n; ++k) squares += (f(k) - mean) * (f(k) - mean);
  return {mean, std::sqrt(squares / (n - 1) / n)};
}

TEST(CouetteRoutes, SyntheticSamplesFitTheirSpec) {
  json spec = couette_sweep(1)["base"];
  spec["seed"] = 1;
  EXPECT_EQ(spec_from_json(spec).bin_count(), kBins);
  EXPECT_NEAR(rotations_at(kSamples - 1), 80.2, 0.02);
}

TEST_F(CouetteRoutesTest, ProfilesAreTheSeedMeansOfEachWindowWithTheirErrors) {
  run_couette_jobs(4, false);
  const json answer = get_json("/api/v1/curves/couette?" + kPoint);
  EXPECT_EQ(answer["seeds"], 4);
  EXPECT_TRUE(answer["in_progress"].get<bool>());
  EXPECT_NEAR(answer["ring_speed"].get<double>(), kRingSpeed, 1e-15);
  ASSERT_EQ(answer["r"].size(), static_cast<std::size_t>(kBins));
  EXPECT_NEAR(answer["r"][0].get<double>(), 10.5, 1e-12);
  EXPECT_NEAR(answer["distance"][14].get<double>(), 14.5, 1e-12);
  ASSERT_EQ(answer["windows"].size(), 2u);
  const json& late = answer["windows"][1];
  EXPECT_EQ(late["from_rotation"], 60.0);
  EXPECT_EQ(late["to_rotation"], 80.0);
  EXPECT_EQ(late["seeds"], 4);

  // v_theta / (Omega R_1) in bin b is the seeds' mean of exp(-(b + 1/2) / xi_k): the same
  // in both windows (the plug flow before rotation 20 is outside both).
  for (const json& window : answer["windows"]) {
    for (int b : {0, 3, 9}) {
      const auto [mean, error] =
          over_seeds(4, [b](int k) { return std::exp(-(b + 0.5) / decay_length_of(k)); });
      EXPECT_NEAR(window["v_theta_over_ring"][b].get<double>(), mean, 1e-12) << b;
      EXPECT_NEAR(window["v_theta_over_ring_error"][b].get<double>(), error, 1e-12) << b;
    }
    EXPECT_NEAR(window["phi"][7].get<double>(), 0.845, 1e-12);
    // Each seed's decay length is its xi exactly: 3.25 +- std(2.5, 3, 3.5, 4) / 2.
    const auto [xi, xi_error] = over_seeds(4, decay_length_of);
    EXPECT_NEAR(window["decay_length"].get<double>(), xi, 1e-9);
    EXPECT_NEAR(window["decay_length_error"].get<double>(), xi_error, 1e-9);
    EXPECT_EQ(window["decay_seeds"], 4);
    // v_theta falls to a tenth of the ring speed at about xi ln 10 (within 2 %: linear
    // between bin centres 1 apart), with the seeds' scatter of it.
    EXPECT_NEAR(window["band_width"].get<double>(), xi * std::log(10.0),
                0.02 * xi * std::log(10.0));
    EXPECT_NEAR(window["band_width_error"].get<double>(), xi_error * std::log(10.0),
                0.05 * xi_error * std::log(10.0));
    EXPECT_EQ(window["band_seeds"], 4);
  }
  // dv_theta2: 2e-4 k over 60-80; over 20-80 the samples before rotation 60 count 1e-4 k.
  const auto [late_mean, late_error] = over_seeds(4, [](int k) { return 2e-4 * k; });
  EXPECT_NEAR(late["dv_theta2"][5].get<double>(), late_mean, 1e-15);
  EXPECT_NEAR(late["dv_theta2_error"][5].get<double>(), late_error, 1e-15);
  double before = 0, after = 0;
  for (std::uint64_t i = 0; i < kSamples; ++i) {
    const double r = rotations_at(i);
    if (r >= 20.0 && r < 60.0) before += 1;
    if (r >= 60.0 && r <= 80.0) after += 1;
  }
  const double weight = (before + 2.0 * after) / (before + after);
  EXPECT_NEAR(answer["windows"][0]["dv_theta2"][5].get<double>(), 1e-4 * 2.5 * weight, 1e-15);

  // A window before rotation 20 sees the plug flow: the ratio never falls to a tenth.
  const json early =
      get_json("/api/v1/curves/couette?" + kPoint + "&from_rotation=1&to_rotation=10");
  ASSERT_EQ(early["windows"].size(), 1u);
  EXPECT_NEAR(early["windows"][0]["v_theta_over_ring"][14].get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(early["windows"][0]["band_width"].is_null());
  EXPECT_EQ(early["windows"][0]["band_seeds"], 0);
  // Chosen windows, and the band at another fraction: exp(-x / xi) = 0.5 at xi ln 2.
  const json chosen =
      get_json("/api/v1/curves/couette?" + kPoint + "&windows=30-50,50-70,70-80&band_fraction=0.5");
  ASSERT_EQ(chosen["windows"].size(), 3u);
  EXPECT_EQ(chosen["windows"][2]["from_rotation"], 70.0);
  EXPECT_NEAR(chosen["windows"][1]["band_width"].get<double>(), 3.25 * std::log(2.0),
              0.02 * 3.25 * std::log(2.0));
}

TEST_F(CouetteRoutesTest, BandTableHasARowPerPointAndWindow) {
  run_couette_jobs(3, true);
  const json table =
      get_json("/api/v1/tables/couette_band?phi=0.845&R_1=10&R_2=25&bin_height=1&dt=0.01");
  EXPECT_EQ(table["vary"], "Omega");
  EXPECT_FALSE(table["in_progress"].get<bool>());
  ASSERT_EQ(table["rows"].size(), 2u);
  const json profiles = get_json("/api/v1/curves/couette?" + kPoint);
  for (int w = 0; w < 2; ++w) {
    EXPECT_EQ(table["rows"][w]["Omega"], kOmega);
    EXPECT_EQ(table["rows"][w]["seeds"], 3);
    EXPECT_EQ(table["rows"][w]["band_width"], profiles["windows"][w]["band_width"]);
    EXPECT_EQ(table["rows"][w]["decay_length"], profiles["windows"][w]["decay_length"]);
  }
  const auto csv =
      get("/api/v1/tables/couette_band?phi=0.845&R_1=10&R_2=25&bin_height=1&dt=0.01&format=csv");
  EXPECT_EQ(csv.status, 200);
  EXPECT_EQ(csv.body.substr(0, csv.body.find('\n')),
            "Omega,from_rotation,to_rotation,seeds,band_width,band_width_error,band_seeds,"
            "decay_length,decay_length_error,decay_seeds,ring_speed,rotations_reached,in_progress");
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 3);
  const auto profile_csv = get("/api/v1/curves/couette?" + kPoint + "&format=csv");
  EXPECT_EQ(std::count(profile_csv.body.begin(), profile_csv.body.end(), '\n'), 1 + 2 * kBins);
}

TEST_F(CouetteRoutesTest, TracersAreServedAtTheAskedRotationsWithTheirPaths) {
  run_couette_jobs(2, true);
  const json answer = get_json("/api/v1/curves/couette_tracers?" + kPoint);
  ASSERT_EQ(answer["series"].size(), 2u);
  EXPECT_EQ(answer["rotations"], json({2.0, 6.0, 19.0}));
  const json& series = answer["series"][0];
  EXPECT_EQ(series["tracers"], 2);
  ASSERT_EQ(series["snapshots"].size(), 3u);
  const double half_sample = 0.5 * kOmega * kSampleInterval / (2.0 * std::numbers::pi);
  for (const json& snapshot : series["snapshots"]) {
    const double served = snapshot["rotations"].get<double>();
    EXPECT_LE(std::abs(served - snapshot["asked_rotations"].get<double>()), half_sample + 1e-12);
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(snapshot["tracers"][2 * k].get<double>(),
                  kTracerRadius[k] * std::cos(0.2 * served), 1e-12);
      EXPECT_NEAR(snapshot["tracers"][2 * k + 1].get<double>(),
                  kTracerRadius[k] * std::sin(0.2 * served), 1e-12);
    }
  }
  // Every sample is on the path (504 < 2000).
  EXPECT_EQ(series["paths"][1]["x"].size(), kSamples);
  EXPECT_NEAR(series["paths"][1]["y"][10].get<double>(), 24.0 * std::sin(0.2 * rotations_at(10)),
              1e-12);
  // A rotation not reached yet is left out.
  const json later = get_json("/api/v1/curves/couette_tracers?" + kPoint + "&rotations=19,500");
  EXPECT_EQ(later["series"][0]["snapshots"].size(), 1u);
}

TEST_F(CouetteRoutesTest, BadKeysAre400AndUnknownPointsAre404NamingThem) {
  run_couette_jobs(1, true);
  auto message = [](const testing::RawHttpReply& reply) {
    return reply.json_body()["error"]["message"].get<std::string>();
  };
  const auto unknown = get("/api/v1/curves/couette?" + kPoint + "&Omegaa=1");
  EXPECT_EQ(unknown.status, 400);
  EXPECT_NE(message(unknown).find("'Omegaa'"), std::string::npos) << unknown.body;
  const auto windows = get("/api/v1/curves/couette?" + kPoint + "&windows=20to80");
  EXPECT_EQ(windows.status, 400);
  EXPECT_NE(message(windows).find("'windows'"), std::string::npos) << windows.body;
  const auto fraction = get("/api/v1/curves/couette?" + kPoint + "&band_fraction=2");
  EXPECT_EQ(fraction.status, 400);
  EXPECT_NE(message(fraction).find("'band_fraction'"), std::string::npos) << fraction.body;
  const auto missing = get("/api/v1/curves/couette?phi=0.845");
  EXPECT_EQ(missing.status, 400);
  EXPECT_NE(message(missing).find("'Omega'"), std::string::npos) << missing.body;
  const auto nowhere = get("/api/v1/curves/couette?phi=0.845&Omega=0.02&R_1=10&R_2=25");
  EXPECT_EQ(nowhere.status, 404);
  EXPECT_NE(message(nowhere).find("\"Omega\":0.02"), std::string::npos) << nowhere.body;
  // The planar routes do not serve a Couette point.
  EXPECT_EQ(get("/api/v1/curves/profiles?" + kPoint).status, 400);
}

}  // namespace
}  // namespace shearflow
