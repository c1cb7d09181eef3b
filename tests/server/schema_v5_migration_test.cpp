#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "migrations.hpp"
#include "schema_migrator.hpp"
#include "server_test_support.hpp"
#include "sqlite_db.hpp"
#include "store.hpp"

namespace shearflow {
namespace {

using nlohmann::json;
using testing::TempDatabase;

// tests/server/data/schema_v5.db: written by the schema-5 server, whose samples_stored
// events carry their samples inline (scripts/make-schema-v5-fixture.sh regenerates it):
// small_sweep run by a real worker, then extended to t_end = 1.5.
class SchemaV5Migration : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::copy_file(SHEARFLOW_SOURCE_DIR "/tests/server/data/schema_v5.db", file.path());
    SqliteDatabase db(file.path());
    ASSERT_EQ(schema_version(db), 5);
    events = db.query_int("SELECT COUNT(*) FROM events");
    inline_samples = db.query_int(
        "SELECT COALESCE(SUM(json_array_length(payload, '$.samples')), 0) FROM events "
        "WHERE type = 'samples_stored' AND json_type(payload, '$.samples[0]') = 'object'");
    samples = db.query_int("SELECT COUNT(*) FROM samples");
  }

  TempDatabase file;
  std::int64_t events = 0;
  std::int64_t inline_samples = 0;
  std::int64_t samples = 0;
};

TEST_F(SchemaV5Migration, TheFixtureHoldsInlineSamplesOfCompletedExtendedJobs) {
  EXPECT_GT(inline_samples, 0);
  EXPECT_EQ(inline_samples, samples);
  Store store(file.path());
  EXPECT_EQ(store.jobs_by_state().at("completed"), 4);
  for (const JobRecord& job : store.jobs({})) EXPECT_EQ(job.samples_stored, 6u) << job.id;
}

TEST_F(SchemaV5Migration, MigratesAndRebuildsIdenticalProjections) {
  Store store(file.path());
  EXPECT_EQ(store.schema_version(), static_cast<int>(embedded_migrations().size()));
  EXPECT_EQ(store.schema_version(), 6);
  const std::string migrated = store.projection_dump();
  EXPECT_EQ(store.rebuild_projections(), events);
  EXPECT_EQ(store.projection_dump(), migrated);
  EXPECT_EQ(store.counters().samples, samples);
}

TEST_F(SchemaV5Migration, AMigratedDatabaseStoresNewSamplesOnceAndRebuildsIdentically) {
  std::string job_id;
  {
    Store store(file.path());
    json sweep = testing::small_sweep();
    sweep["base"]["t_end"] = 2.0;  // 8 samples: the jobs run on from their 6
    EXPECT_EQ(store.submit_sweep(sweep).extended, 4);
    const auto lease = store.lease("w");
    ASSERT_TRUE(lease);
    job_id = lease->job_id;
    ASSERT_EQ(lease->samples_stored, 6u);
    EXPECT_EQ(store.store_samples(job_id, lease->attempt, testing::fake_samples(6, 8)).stored, 2);
    store.complete(job_id, lease->attempt);
  }
  Store store(file.path());
  const std::string live = store.projection_dump();
  EXPECT_EQ(store.rebuild_projections(), events + 8);  // sweep, 4 extensions, lease, samples, end
  EXPECT_EQ(store.projection_dump(), live);

  SqliteDatabase db(file.path());
  EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM samples"), samples + 2);
  auto row = db.prepare(
      "SELECT payload FROM events WHERE type = 'samples_stored' AND job_id = ? "
      "ORDER BY seq DESC LIMIT 1");
  row.bind_all(job_id);
  ASSERT_TRUE(row.step());
  EXPECT_EQ(json::parse(row.column_text(0)),
            (json{{"first_index", 6}, {"count", 2}, {"samples", {6, 7}}}));
}

TEST_F(SchemaV5Migration, SamplesBecomeAppendOnly) {
  { Store store(file.path()); }
  SqliteDatabase db(file.path());
  EXPECT_THROW(db.exec("UPDATE samples SET time = 0"), std::runtime_error);
  EXPECT_THROW(db.exec("DELETE FROM samples"), std::runtime_error);
  EXPECT_EQ(db.query_int("SELECT COUNT(*) FROM samples"), samples);
}

}  // namespace
}  // namespace shearflow
