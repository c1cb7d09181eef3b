#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "aggregate_routes.hpp"
#include "json/spec_json.hpp"
#include "server_test_support.hpp"
#include "simulation.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;
using testing::TempDatabase;

// Two seeds of a small glass run (about 170 disks) at four temperatures, 60 time units
// each, the first 30 not measured: the real engine, stored through the real store.
class GlassRouteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store = std::make_unique<Store>(file.path());
    const json sweep = {{"name", "glass"},
                        {"base",
                         {{"protocol", "glass"},
                          {"phi", 0.9},
                          {"L_y", 12.0},
                          {"aspect", 1.0},
                          {"dt", 0.04},
                          {"sample_interval", 1.0},
                          {"temperatures", {0.03, 0.022, 0.016, 0.012}},
                          {"temperature_interval", 60.0},
                          {"equilibration_time", 30.0},
                          {"t_end", 240.0}}},
                        {"seeds", 2}};
    store->submit_sweep(sweep);
    while (const auto lease = store->lease("test:1")) {
      Simulation simulation(spec_from_json(lease->spec));
      json batch = json::array();
      simulation.advance(UINT64_MAX, [&](const Sample& s) { batch.push_back(sample_to_json(s)); });
      store->store_samples(lease->job_id, lease->attempt, batch);
      store->complete(lease->job_id, lease->attempt);
    }
  }

  TempDatabase file;
  std::unique_ptr<Store> store;
};

TEST_F(GlassRouteTest, ServesTauPerTemperatureAndTheFit) {
  const json body = json::parse(answer_aggregate(*store, "tables/tg", {{"phi", "0.9"}}).body);
  ASSERT_EQ(body.at("rows").size(), 4u);
  EXPECT_EQ(body.at("seeds"), 2);
  double previous_T = 1.0;
  for (const json& row : body.at("rows")) {
    EXPECT_LT(row.at("T").get<double>(), previous_T);  // by decreasing T
    previous_T = row.at("T").get<double>();
    EXPECT_EQ(row.at("seeds"), 2);
    EXPECT_EQ(row.at("samples"), 2 * 30);
    // Liquid at these temperatures: C(k_0, t) falls to 1/e within the 30 measured units.
    ASSERT_TRUE(row.at("tau").is_number()) << row.dump();
    EXPECT_GT(row.at("tau").get<double>(), 0.0);
    EXPECT_LT(row.at("tau").get<double>(), 30.0);
    EXPECT_GT(row.at("k_0").get<double>(), 3.0);
    EXPECT_LT(row.at("k_0").get<double>(), 8.0);
    EXPECT_NEAR(row.at("C").at(0).get<double>(), 1.0, 1e-12);
  }
  ASSERT_EQ(body.at("fits").size(), 1u);
  EXPECT_EQ(body.at("fits").at(0).at("seeds"), 2);
  EXPECT_EQ(body.at("T_g"), body.at("fits").at(0).at("T_g"));
}

TEST_F(GlassRouteTest, CsvHasTheDocumentedColumns) {
  const AggregateResponse csv =
      answer_aggregate(*store, "tables/tg", {{"phi", "0.9"}, {"format", "csv"}});
  EXPECT_EQ(csv.content_type, "text/csv");
  std::istringstream lines(csv.body);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header,
            "T,tau,tau_error,seeds,samples,k_0,S_k0,k_shell,tau_self,tau_self_error,"
            "tau_self_plain,equilibrated,tau_0,tau_0_error,A,A_error,T_0,T_0_error,T_g,"
            "T_g_error,phi,key");
  int rows = 0;
  for (std::string line; std::getline(lines, line);) ++rows;
  EXPECT_EQ(rows, 4);
}

TEST_F(GlassRouteTest, RefusesAnUnknownPointOrFormat) {
  EXPECT_THROW(answer_aggregate(*store, "tables/tg", {{"phi", "0.85"}}), NotFoundError);
  EXPECT_THROW(answer_aggregate(*store, "tables/tg", {{"phi", "0.9"}, {"format", "xml"}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace shearflow
