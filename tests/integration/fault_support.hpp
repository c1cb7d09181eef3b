#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cluster.hpp"
#include "json/spec_json.hpp"
#include "sample.hpp"

namespace shearflow::testing {

// Sample batches every 0.2 s, so that the tests' waits on stored samples stay short.
inline const std::vector<std::string> kFastUploads = {"--upload-interval", "0.2"};

inline void sleep_seconds(double seconds) {
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

inline std::vector<std::string> joined(std::vector<std::string> first,
                                       const std::vector<std::string>& more) {
  first.insert(first.end(), more.begin(), more.end());
  return first;
}

inline std::string current_test_name() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string(info->test_suite_name()) + "." + info->name();
}

// Runs one SQL statement with the sqlite3 CLI (read-only, so a test never changes the
// database it checks) and returns its output, trailing newline dropped.
inline std::string sqlite_query(const std::filesystem::path& db, const std::string& sql) {
  const std::string command = "sqlite3 -readonly -bail '" + db.string() + "' \"" + sql + "\" 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run sqlite3");
  std::string output;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
    output.append(buffer, n);
  const int status = ::pclose(pipe);
  while (!output.empty() && output.back() == '\n') output.pop_back();
  if (status != 0) throw std::runtime_error("sqlite3 failed: " + output);
  return output;
}

// What a database left by a killed server must satisfy: SQLite finds it intact, every
// event's payload is whole JSON, and the samples projection holds exactly the samples
// that the samples_stored events carry (events and projections commit together).
inline void expect_database_consistent(const std::filesystem::path& db) {
  EXPECT_EQ(sqlite_query(db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(sqlite_query(db, "SELECT COUNT(*) FROM events WHERE json_valid(payload) = 0"), "0");
  EXPECT_EQ(sqlite_query(db,
                         "SELECT (SELECT COUNT(*) FROM samples) = (SELECT COALESCE(SUM("
                         "json_array_length(payload, '$.samples')), 0) FROM events WHERE type = "
                         "'samples_stored')"),
            "1");
  EXPECT_EQ(sqlite_query(db,
                         "SELECT COUNT(*) FROM jobs j WHERE samples_stored != (SELECT COUNT(*) "
                         "FROM samples s WHERE s.job_id = j.job_id)"),
            "0");
}

// A sample that fits the job of `spec` at `index` (right bins, steps and times), with
// made-up observables: for uploads that stand in for a worker.
inline nlohmann::json made_up_sample(const ExperimentSpec& spec, std::uint64_t index,
                                     double marker = 0.0) {
  Sample sample;
  sample.index = index;
  sample.step = (index + 1) * spec.steps_per_sample();
  sample.time = static_cast<double>(sample.step) * spec.dt;
  const int bins = spec.bin_count();
  sample.bin_height = spec.L_y / bins;
  for (int bin = 0; bin < bins; ++bin) {
    sample.v_x.push_back(marker + 0.01 * bin);
    sample.v_y.push_back(0.0);
    sample.dvy2.push_back(1e-4);
    sample.phi.push_back(0.85);
  }
  sample.shear_stress = 1e-6 * static_cast<double>(index) + marker;
  return sample_to_json(sample);
}

// The job's samples are exactly 0 .. expected-1, and the event log holds each once.
inline void expect_samples_stored_once(const Cluster& cluster, const nlohmann::json& job) {
  const std::string id = job.at("id");
  const auto expected = job.at("samples_expected").get<std::size_t>();
  const auto samples = cluster.samples(id);
  ASSERT_EQ(samples.size(), expected) << "job " << id;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ASSERT_EQ(samples[i].at("index").get<std::size_t>(), i) << "job " << id;
  }
  std::size_t logged = 0;
  const nlohmann::json answer = cluster.get("/api/v1/jobs/" + id + "/events");
  for (const nlohmann::json& event : answer.at("events")) {
    if (event.at("type") == "samples_stored") {
      logged += event.at("payload").at("count").get<std::size_t>();
    }
  }
  EXPECT_EQ(logged, expected) << "job " << id << ": samples in the event log";
}

// The job's stored samples equal, bit for bit, an uninterrupted `shearflow run`.
inline void expect_bit_identical_to_uninterrupted_run(const Cluster& cluster,
                                                      const std::string& job_id) {
  const nlohmann::json job = cluster.job(job_id);
  const auto reference = cluster.reference_samples(job.at("spec"), job_id);
  const auto stored = cluster.samples(job_id);
  ASSERT_EQ(stored.size(), reference.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    ASSERT_EQ(stored[i], reference[i])
        << "sample " << i << " of job " << job_id << " differs from the uninterrupted run";
  }
}

inline bool all_jobs_completed(const Cluster& cluster) {
  const auto jobs = cluster.jobs();
  if (jobs.empty()) return false;
  for (const auto& job : jobs) {
    if (job.at("state") != "completed") return false;
  }
  return true;
}

// Prints a figure for docs/RELIABILITY.md and records it in the test's XML output.
inline void report(const std::string& key, long long value) {
  ::testing::Test::RecordProperty(key, std::to_string(value));
  std::printf("[ figure   ] %s = %lld\n", key.c_str(), value);
  std::fflush(stdout);
}

}  // namespace shearflow::testing
