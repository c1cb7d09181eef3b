#include "sweep_expansion.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "json/spec_json.hpp"
#include "server_test_support.hpp"
#include "sha256.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

// The message of the std::invalid_argument that `request` raises, or "" if none.
std::string rejection(const json& request) {
  try {
    expand_sweep(request);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(Sha256, MatchesTheFipsTestVectors) {
  EXPECT_EQ(sha256_hex(std::string_view("")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex(std::string_view("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(
      sha256_hex(std::string_view("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
      "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(SweepExpansion, MakesOneJobPerGridPointAndSeed) {
  json request = testing::small_sweep();
  request["grid"]["phi"] = {0.8, 0.85, 0.9};
  const ExpandedSweep sweep = expand_sweep(request);
  EXPECT_EQ(sweep.jobs.size(), 2u * 3u * 2u);
  std::set<std::string> points;
  for (const SweepJob& job : sweep.jobs) {
    points.insert(std::to_string(job.spec.u) + "/" + std::to_string(job.spec.phi) + "/" +
                  std::to_string(job.spec.seed));
  }
  EXPECT_EQ(points.size(), sweep.jobs.size());
}

TEST(SweepExpansion, AGridOverBtKeepsTheFrictionlessJobId) {
  json request = testing::small_sweep();
  request["grid"] = {{"b_t", {0, 0.00452}}};
  const ExpandedSweep sweep = expand_sweep(request);
  json plain = testing::small_sweep();
  plain.erase("grid");
  const ExpandedSweep frictionless = expand_sweep(plain);
  ASSERT_EQ(sweep.jobs.size(), 2u * frictionless.jobs.size());
  EXPECT_EQ(sweep.jobs[0].id, frictionless.jobs[0].id);  // b_t = 0: the id without b_t
  EXPECT_NE(sweep.jobs[1].id, frictionless.jobs[0].id);
  EXPECT_DOUBLE_EQ(sweep.jobs[1].spec.b_t, 0.00452);
  EXPECT_NE(
      rejection({{"name", "x"}, {"base", {{"phi", 0.9}, {"t_end", 10}, {"b_t", -1}}}, {"seeds", 1}})
          .find("'b_t'"),
      std::string::npos);
}

TEST(SweepExpansion, VariesSeedsSlowestSoEveryPointGetsAFirstSeedEarly) {
  const ExpandedSweep sweep = expand_sweep(testing::small_sweep());
  ASSERT_EQ(sweep.jobs.size(), 4u);
  EXPECT_EQ(sweep.jobs[0].spec.seed, 1u);
  EXPECT_EQ(sweep.jobs[1].spec.seed, 1u);
  EXPECT_EQ(sweep.jobs[2].spec.seed, 2u);
  EXPECT_DOUBLE_EQ(sweep.jobs[0].spec.u, 0.1);
  EXPECT_DOUBLE_EQ(sweep.jobs[1].spec.u, 0.2);
}

TEST(SweepExpansion, AnEmptyGridIsTheBasePointAlone) {
  json request = testing::small_sweep();
  request.erase("grid");
  request["seeds"] = json::array({7});
  const ExpandedSweep sweep = expand_sweep(request);
  ASSERT_EQ(sweep.jobs.size(), 1u);
  EXPECT_EQ(sweep.jobs[0].spec.seed, 7u);
  EXPECT_DOUBLE_EQ(sweep.jobs[0].spec.phi, 0.85);
}

TEST(SweepExpansion, SeedsNMeansOneToN) {
  json request = testing::small_sweep();
  request["seeds"] = 3;
  request.erase("grid");
  const ExpandedSweep sweep = expand_sweep(request);
  ASSERT_EQ(sweep.jobs.size(), 3u);
  EXPECT_EQ(sweep.jobs[0].spec.seed, 1u);
  EXPECT_EQ(sweep.jobs[2].spec.seed, 3u);
}

TEST(SweepExpansion, JobIdIsTheHashOfTheCanonicalTrajectory) {
  const ExpandedSweep sweep = expand_sweep(testing::small_sweep());
  for (const SweepJob& job : sweep.jobs) {
    EXPECT_EQ(job.canonical, canonical_spec(job.spec));
    EXPECT_EQ(job.trajectory, canonical_trajectory(job.spec));
    EXPECT_EQ(job.trajectory.find("t_end"), std::string::npos);
    EXPECT_EQ(job.id, sha256_hex(job.trajectory).substr(0, 16));
  }
}

TEST(SweepExpansion, ALaterTEndIsTheSameJobAndGridPointsOfOneTrajectoryKeepTheLongest) {
  json sweep = testing::small_sweep();
  const ExpandedSweep first = expand_sweep(sweep);
  sweep["base"]["t_end"] = 2 * sweep["base"]["t_end"].get<double>();
  const ExpandedSweep longer = expand_sweep(sweep);
  ASSERT_EQ(first.jobs.size(), longer.jobs.size());
  for (std::size_t i = 0; i < first.jobs.size(); ++i)
    EXPECT_EQ(first.jobs[i].id, longer.jobs[i].id);

  sweep["grid"]["t_end"] = json::array({100.0, 300.0, 200.0});
  const ExpandedSweep gridded = expand_sweep(sweep);
  ASSERT_EQ(gridded.jobs.size(), first.jobs.size());
  for (const SweepJob& job : gridded.jobs) EXPECT_EQ(job.spec.t_end, 300.0);
}

TEST(SweepExpansion, TheSameSweepGivesTheSameIds) {
  const ExpandedSweep first = expand_sweep(testing::small_sweep());
  json reordered = testing::small_sweep();
  reordered["base"]["u"] = 0.0;       // overridden by the grid
  reordered["base"]["b_n"] = 0.0375;  // the default, spelled out
  const ExpandedSweep second = expand_sweep(reordered);
  ASSERT_EQ(first.jobs.size(), second.jobs.size());
  for (std::size_t i = 0; i < first.jobs.size(); ++i)
    EXPECT_EQ(first.jobs[i].id, second.jobs[i].id);
}

TEST(SweepExpansion, FloatsThatPrintAlikeNameOneJob) {
  json a = testing::small_sweep();
  a["grid"]["u"] = {0.3};
  json b = testing::small_sweep();
  b["grid"]["u"] = {0.1 + 0.2};
  EXPECT_EQ(expand_sweep(a).jobs[0].id, expand_sweep(b).jobs[0].id);
}

TEST(SweepExpansion, DuplicatePointsBecomeOneJob) {
  json request = testing::small_sweep();
  request["grid"]["u"] = {0.1, 0.1};
  EXPECT_EQ(expand_sweep(request).jobs.size(), 2u);  // one point, two seeds
}

TEST(SweepExpansion, RefusesGridKeysThatAreNotSpecKeys) {
  json request = testing::small_sweep();
  request["grid"]["velocity"] = {1.0};
  const std::string message = rejection(request);
  EXPECT_NE(message.find("grid.velocity"), std::string::npos) << message;
}

TEST(SweepExpansion, RefusesSeedInTheGrid) {
  json request = testing::small_sweep();
  request["grid"]["seed"] = {1, 2};
  EXPECT_NE(rejection(request).find("seeds"), std::string::npos);
}

TEST(SweepExpansion, NamesTheGridPointOfAnInvalidSpec) {
  json request = testing::small_sweep();
  request["grid"]["u"] = {0.1, 42.0};
  const std::string message = rejection(request);
  EXPECT_NE(message.find("\"u\":42"), std::string::npos) << message;
  EXPECT_NE(message.find("'u'"), std::string::npos) << message;
}

// A list of grids is their union, each point with its own values (here its own t_end);
// a point in two grids is one job at the longest t_end.
TEST(SweepExpansion, AListOfGridsIsTheirUnion) {
  json request = testing::small_sweep();
  request["seeds"] = 2u;  // as parsed from text: unsigned
  auto grid = [](std::vector<double> u, double t_end) {
    return json{{"u", u}, {"t_end", json::array({t_end})}};
  };
  request["grid"] = json::array({grid({0.1, 0.2}, 2.0), grid({0.3}, 5.0), grid({0.2}, 3.0)});
  EXPECT_EQ(requested_job_count(request), 8u);
  const ExpandedSweep sweep = expand_sweep(request);
  ASSERT_EQ(sweep.jobs.size(), 6u);  // u = 0.2 in two grids: one job per seed
  std::map<double, double> t_end_of_u;
  for (const auto& job : sweep.jobs) t_end_of_u[job.spec.u] = job.spec.t_end;
  EXPECT_EQ(t_end_of_u, (std::map<double, double>{{0.1, 2.0}, {0.2, 3.0}, {0.3, 5.0}}));
  EXPECT_EQ(sweep.request["grid"], request["grid"]);
  // Seeds vary slowest across the grids too.
  EXPECT_EQ(sweep.jobs[0].spec.seed, 1u);
  EXPECT_EQ(sweep.jobs[2].spec.seed, 1u);
  EXPECT_EQ(sweep.jobs[3].spec.seed, 2u);

  json empty_list = request;
  empty_list["grid"] = json::array();
  EXPECT_NE(rejection(empty_list).find("'grid'"), std::string::npos);
  json bad_member = request;
  bad_member["grid"][1] = 3;
  EXPECT_NE(rejection(bad_member).find("grid[1]"), std::string::npos);
  json empty_values = request;
  empty_values["grid"][2]["u"] = json::array();
  EXPECT_NE(rejection(empty_values).find("grid[2].u"), std::string::npos);
  json not_a_key = request;
  not_a_key["grid"][0]["colour"] = json::array({1});
  EXPECT_NE(rejection(not_a_key).find("grid[0].colour"), std::string::npos);
}

// A union whose grids multiply past the job limit (here 3e9 points) is refused at once,
// as one grid is, without expanding anything.
TEST(SweepExpansion, AUnionOfGridsPastTheJobLimitIsRefused) {
  json values = json::array();
  for (int k = 0; k < 1000; ++k) values.push_back(0.1 + 1e-4 * k);
  json request = testing::small_sweep();
  request["seeds"] = 2u;  // as parsed from text: unsigned
  const json huge = {{"u", values}, {"phi", values}, {"b_n", values}};
  request["grid"] = json::array({huge, huge, huge});
  EXPECT_GT(requested_job_count(request), kMaxJobsPerSweep);
  EXPECT_THROW(expand_sweep(request), LimitExceededError);
}

TEST(SweepExpansion, RefusesMalformedRequests) {
  json no_name = testing::small_sweep();
  no_name.erase("name");
  EXPECT_NE(rejection(no_name).find("'name'"), std::string::npos);

  json bad_seeds = testing::small_sweep();
  bad_seeds["seeds"] = 0;
  EXPECT_NE(rejection(bad_seeds).find("'seeds'"), std::string::npos);

  json negative_seed = testing::small_sweep();
  negative_seed["seeds"] = {1, -2};
  EXPECT_NE(rejection(negative_seed).find("seeds[1]"), std::string::npos);

  json both = testing::small_sweep();
  both["base"]["seed"] = 3;
  EXPECT_NE(rejection(both).find("base.seed"), std::string::npos);

  json empty_values = testing::small_sweep();
  empty_values["grid"]["u"] = json::array();
  EXPECT_NE(rejection(empty_values).find("grid.u"), std::string::npos);

  json unknown = testing::small_sweep();
  unknown["priority"] = 1;
  EXPECT_NE(rejection(unknown).find("priority"), std::string::npos);

  json too_many = testing::small_sweep();
  too_many["seeds"] = 100000;
  EXPECT_NE(rejection(too_many).find("exceeds"), std::string::npos);

  EXPECT_FALSE(rejection(json::array()).empty());
}

}  // namespace
}  // namespace shearflow
