#include <gtest/gtest.h>

#include <string>

#include "json/spec_json.hpp"
#include "simulation.hpp"
#include "store_errors.hpp"
#include "sweep_expansion.hpp"
#include "upload_checks.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

ExperimentSpec couette_job() {
  return spec_from_json(json{{"geometry", "couette"},
                             {"phi", 0.845},
                             {"seed", 1},
                             {"t_end", 10.0},
                             {"sample_interval", 1.0},
                             {"R_1", 10.0},
                             {"R_2", 20.0},
                             {"bin_height", 2.5},
                             {"Omega", 0.01}});
}

// A Couette sample that fits couette_job(): 4 radial bins, ending at step 100 * (index + 1).
Sample couette_sample(std::uint64_t index) {
  Sample s;
  s.index = index;
  s.step = (index + 1) * 100;  // sample_interval 1 at the default dt 0.01
  s.time = static_cast<double>(index + 1);
  s.bin_height = 2.5;
  s.phi = {0.8, 0.82, 0.84, 0.85};
  s.v_theta = {0.08, 0.02, 0.001, 0.0};
  s.v_r = {0.0, 0.0, 0.0, 0.0};
  s.dv_theta2 = {1e-3, 1e-4, 1e-5, 1e-6};
  s.torque_inner = 2.0;
  s.torque_outer = -2.0;
  s.rotations = 0.01 * s.time / (2.0 * 3.141592653589793);
  s.tracers = {18.0, 0.0, 16.5, 0.0};
  return s;
}

std::string upload_refusal(const Sample& sample, const ExperimentSpec& spec) {
  try {
    check_sample_fits_job(sample, spec, 2);
  } catch (const UnprocessableError& error) {
    return error.what();
  }
  return "";
}

TEST(CouetteUpload, AcceptsRadialProfilesOfTheJobsBinCount) {
  EXPECT_EQ(upload_refusal(couette_sample(0), couette_job()), "");
  EXPECT_EQ(upload_refusal(sample_from_json(sample_to_json(couette_sample(3))), couette_job()), "");
}

TEST(CouetteUpload, RefusesShortRadialProfilesAndPlanarProfilesNamingTheField) {
  Sample short_profile = couette_sample(0);
  short_profile.dv_theta2.pop_back();
  EXPECT_NE(upload_refusal(short_profile, couette_job()).find("samples[2].dv_theta2 has 3 bins"),
            std::string::npos);
  Sample with_planar = couette_sample(0);
  with_planar.v_x = {0.0, 0.0, 0.0, 0.0};
  EXPECT_NE(upload_refusal(with_planar, couette_job()).find("samples[2].v_x has 4 bins"),
            std::string::npos);
  Sample odd_tracers = couette_sample(0);
  odd_tracers.tracers.pop_back();
  EXPECT_NE(upload_refusal(odd_tracers, couette_job()).find("samples[2].tracers"),
            std::string::npos);
  Sample bad_torque = couette_sample(0);
  bad_torque.torque_outer = HUGE_VAL;
  EXPECT_NE(upload_refusal(bad_torque, couette_job()).find("torque_outer"), std::string::npos);
}

TEST(CouetteUpload, RefusesCouetteProfilesInAPlanarJob) {
  const ExperimentSpec planar = spec_from_json(json{{"phi", 0.85},
                                                    {"L_y", 8.0},
                                                    {"aspect", 1.0},
                                                    {"bin_height", 2.0},
                                                    {"t_end", 1.0},
                                                    {"sample_interval", 0.25},
                                                    {"seed", 1}});
  Sample sample = couette_sample(0);
  sample.v_x = sample.v_y = sample.dvy2 = sample.phi = {0.0, 0.0, 0.0, 0.0};
  EXPECT_NE(upload_refusal(sample, planar).find("samples[2].v_theta has 4 bins"), std::string::npos)
      << upload_refusal(sample, planar);
}

TEST(CouetteSweep, GridsVaryTheCouetteKeysAndRefuseThemInPlanarPoints) {
  const ExpandedSweep sweep =
      expand_sweep(json{{"name", "couette omega"},
                        {"base", {{"geometry", "couette"}, {"phi", 0.845}, {"t_end", 100.0}}},
                        {"grid", {{"Omega", {0.01, 0.02}}, {"R_2", {30.0, 35.0}}}},
                        {"seeds", 2}});
  ASSERT_EQ(sweep.jobs.size(), 8u);
  std::set<std::string> ids;
  for (const SweepJob& job : sweep.jobs) {
    EXPECT_EQ(job.spec.geometry, Geometry::Couette);
    ids.insert(job.id);
  }
  EXPECT_EQ(ids.size(), 8u);
  try {
    expand_sweep(json{{"name", "planar with Omega"},
                      {"base", {{"phi", 0.9}, {"t_end", 100.0}}},
                      {"grid", {{"Omega", {0.01}}}},
                      {"seeds", 1}});
    FAIL() << "Omega accepted in a planar sweep";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'Omega'"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace shearflow

namespace shearflow {
namespace {

TEST(CouetteUpload, AcceptsACouetteCheckpointAndRefusesACorruptOne) {
  ExperimentSpec spec = couette_job();
  spec.R_1 = 4.0;
  spec.R_2 = 10.0;
  Simulation simulation(spec);
  simulation.advance(30, {});
  auto bytes = simulation.checkpoint();
  EXPECT_NO_THROW(check_checkpoint_decodes(bytes));
  bytes[bytes.size() / 2] ^= 0x01;
  EXPECT_THROW(check_checkpoint_decodes(bytes), UnprocessableError);
}

}  // namespace
}  // namespace shearflow
