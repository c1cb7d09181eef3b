// shearflow-worker --exit-when-idle: a worker leaves by itself once the server has had
// no job for it for that long (what lets a Slurm array end when its sweep is done).
#include <gtest/gtest.h>

#include <chrono>

#include "fault_support.hpp"

namespace shearflow::testing {
namespace {

using nlohmann::json;

TEST(IdleExit, AWorkerWithExitWhenIdleFinishesTheQueueThenLeavesWithStatus0) {
  Cluster cluster(current_test_name());
  cluster.start_server();
  const json submitted = cluster.submit(tiny_sweep("idle exit", {0.364}, 1, 200.0));
  const std::string job_id = submitted.at("job_ids").at(0);
  ChildProcess& worker =
      cluster.start_worker("w", {"--exit-when-idle", "2", "--upload-interval", "0.2"});
  const auto status = worker.wait(120.0);
  ASSERT_TRUE(status.has_value()) << "still running: " << cluster.log_tail(worker);
  EXPECT_EQ(*status, 0) << cluster.log_tail(worker);
  EXPECT_EQ(cluster.job(job_id).at("state"), "completed");
  EXPECT_NE(worker.log().find("leaving (--exit-when-idle)"), std::string::npos) << worker.log();
}

TEST(IdleExit, AWorkerOnAnEmptyQueueLeavesAfterItsIdleSeconds) {
  Cluster cluster(current_test_name());
  cluster.start_server();
  const auto start = std::chrono::steady_clock::now();
  ChildProcess& worker = cluster.start_worker("w", {"--exit-when-idle", "3"});
  const auto status = worker.wait(60.0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(status.has_value()) << "still running: " << cluster.log_tail(worker);
  EXPECT_EQ(*status, 0) << cluster.log_tail(worker);
  // At least the idle time, at most one idle poll (2 s) and a start-up later.
  EXPECT_GE(seconds, 3.0);
  EXPECT_LE(seconds, 3.0 + 2.0 + 10.0) << "tolerance: one poll and a loaded start-up";
}

}  // namespace
}  // namespace shearflow::testing
