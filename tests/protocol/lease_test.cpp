#include "protocol/lease.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "protocol/paths.hpp"

namespace shearflow::protocol {
namespace {

using nlohmann::json;

Lease resumed_lease() {
  Lease lease;
  lease.job_id = "0123456789abcdef";
  lease.attempt = 3;
  lease.lease_expires_at = 1000.5;
  lease.lease_seconds = 60.0;
  lease.spec = {{"phi", 0.9}, {"seed", 1}, {"t_end", 100.0}};
  lease.samples_stored = 7;
  CheckpointRef checkpoint;
  checkpoint.step = 7000;
  checkpoint.time = 70.0;
  checkpoint.samples_done = 7;
  checkpoint.bytes = 4096;
  checkpoint.sha256 = std::string(64, 'a');
  checkpoint.attempt = 2;
  checkpoint.stored_at = 990.0;
  lease.checkpoint = checkpoint;
  return lease;
}

TEST(Lease, ReadsBackWhatTheServerWrites) {
  const Lease lease = resumed_lease();
  const json body = lease_to_json(lease);
  EXPECT_EQ(body.at("checkpoint").at("url"), "/api/v1/jobs/0123456789abcdef/checkpoint");
  const Lease read = lease_from_json(body);
  EXPECT_EQ(read.job_id, lease.job_id);
  EXPECT_EQ(read.attempt, 3);
  EXPECT_EQ(read.lease_expires_at, 1000.5);
  EXPECT_EQ(read.spec, lease.spec);
  EXPECT_EQ(read.samples_stored, 7u);
  ASSERT_TRUE(read.checkpoint.has_value());
  EXPECT_EQ(read.checkpoint->step, 7000u);
  EXPECT_EQ(read.checkpoint->sha256, lease.checkpoint->sha256);

  Lease fresh = lease;
  fresh.checkpoint.reset();
  EXPECT_FALSE(lease_from_json(lease_to_json(fresh)).checkpoint.has_value());
}

TEST(Lease, AMissingOrMistypedFieldIsAnErrorNamingIt) {
  json body = lease_to_json(resumed_lease());
  body.erase("samples_stored");
  try {
    lease_from_json(body);
    FAIL() << "a lease without samples_stored was read";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'samples_stored' is missing"), std::string::npos)
        << error.what();
  }
  body = lease_to_json(resumed_lease());
  body["checkpoint"]["step"] = "seven";
  try {
    lease_from_json(body);
    FAIL() << "a checkpoint step of text was read";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'step' = \"seven\""), std::string::npos)
        << error.what();
  }
  body = lease_to_json(resumed_lease());
  body["attempt"] = 0;
  EXPECT_THROW(lease_from_json(body), std::invalid_argument);
}

TEST(Paths, AreTheJobRoutesOfTheProtocol) {
  EXPECT_EQ(job_path("0123456789abcdef", "samples"), "/api/v1/jobs/0123456789abcdef/samples");
  EXPECT_EQ(checkpoint_upload_path("0123456789abcdef", 2),
            "/api/v1/jobs/0123456789abcdef/checkpoint?attempt=2");
}

}  // namespace
}  // namespace shearflow::protocol
