#include "spool.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "backoff.hpp"
#include "server_api.hpp"

namespace shearflow::worker {
namespace {

namespace fs = std::filesystem;

class JobSpoolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("shearflow-spool-test-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(JobSpoolTest, KeepsEntriesInOrderAcrossReopening) {
  {
    JobSpool spool = JobSpool::open(root_, "abc123", 2);
    spool.append("samples", "POST", "/api/v1/jobs/abc123/samples", R"({"attempt":2})");
    spool.append("checkpoint", "PUT", "/api/v1/jobs/abc123/checkpoint?attempt=2",
                 std::string("\0\1\2binary", 9));
    spool.append("release", "POST", "/api/v1/jobs/abc123/release", R"({"attempt":2})");
  }
  JobSpool reopened = JobSpool::open(root_, "abc123", 2);
  ASSERT_EQ(reopened.size(), 3u);
  EXPECT_EQ(reopened.front()->kind, "samples");
  reopened.pop_front();
  const auto checkpoint = reopened.front();
  EXPECT_EQ(checkpoint->method, "PUT");
  EXPECT_EQ(checkpoint->body, std::string("\0\1\2binary", 9));
  reopened.pop_front();
  reopened.append("complete", "POST", "/x", "{}");
  EXPECT_EQ(reopened.front()->kind, "release");
  reopened.pop_front();
  EXPECT_EQ(reopened.front()->kind, "complete");
}

TEST_F(JobSpoolTest, DropsHalfWrittenEntries) {
  { JobSpool::open(root_, "job", 1).append("samples", "POST", "/p", "{}"); }
  const fs::path directory = JobSpool::list(root_).at(0);
  std::ofstream(directory / "00000000000000000001.entry.tmp") << "{\"kind\":";
  const JobSpool reopened = JobSpool::open(root_, "job", 1);
  EXPECT_EQ(reopened.size(), 1u);
  EXPECT_FALSE(fs::exists(directory / "00000000000000000001.entry.tmp"));
}

TEST_F(JobSpoolTest, CannotBeAdoptedWhileItsOwnerHoldsIt) {
  JobSpool owned = JobSpool::open(root_, "job", 3);
  owned.append("samples", "POST", "/p", "{}");
  const auto directories = JobSpool::list(root_);
  ASSERT_EQ(directories.size(), 1u);
  EXPECT_FALSE(JobSpool::adopt(directories[0]).has_value());
  EXPECT_THROW(JobSpool::open(root_, "job", 3), std::runtime_error);
}

TEST_F(JobSpoolTest, LeftoverIsAdoptedWithItsLeaseAndRemovedWhole) {
  { JobSpool::open(root_, "job", 4).append("complete", "POST", "/p", "{}"); }
  auto adopted = JobSpool::adopt(JobSpool::list(root_).at(0));
  ASSERT_TRUE(adopted.has_value());
  EXPECT_EQ(adopted->job_id(), "job");
  EXPECT_EQ(adopted->attempt(), 4u);
  EXPECT_EQ(adopted->size(), 1u);
  adopted->remove_all();
  EXPECT_TRUE(JobSpool::list(root_).empty());
}

TEST(Backoff, DoublesUpToItsCeilingAndResetsOnSuccess) {
  Backoff backoff(1.0, 4.0);
  const auto now = Backoff::Clock::now();
  EXPECT_TRUE(backoff.ready(now));
  backoff.failure(now);
  EXPECT_DOUBLE_EQ(backoff.current_delay(), 1.0);
  EXPECT_FALSE(backoff.ready(now));
  backoff.failure(now);
  backoff.failure(now);
  backoff.failure(now);
  EXPECT_DOUBLE_EQ(backoff.current_delay(), 4.0);
  EXPECT_TRUE(backoff.ready(now + std::chrono::seconds(5)));  // 4 s + 20 % jitter at most
  backoff.success();
  EXPECT_TRUE(backoff.ready(now));
}

TEST(WriteOutcome, ClassifiesStatusCodes) {
  auto outcome = [](int status) { return classify(HttpResponse{status, "", ""}); };
  EXPECT_EQ(outcome(200), WriteOutcome::Accepted);
  EXPECT_EQ(outcome(409), WriteOutcome::LeaseLost);
  EXPECT_EQ(outcome(401), WriteOutcome::Unauthorized);
  EXPECT_EQ(outcome(403), WriteOutcome::Unauthorized);
  EXPECT_EQ(outcome(503), WriteOutcome::Retry);
  EXPECT_EQ(outcome(422), WriteOutcome::Rejected);
}

}  // namespace
}  // namespace shearflow::worker
