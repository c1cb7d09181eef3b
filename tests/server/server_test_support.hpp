#pragma once

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "json/spec_json.hpp"
#include "sample.hpp"

namespace shearflow::testing {

// A fresh database path in the temp folder, removed (with its WAL files) at the end.
class TempDatabase {
 public:
  TempDatabase() {
    static std::atomic<int> counter{0};
    path_ = (std::filesystem::temp_directory_path() /
             ("shearflow_server_test_" + std::to_string(getpid()) + "_" +
              std::to_string(counter++) + ".db"))
                .string();
    remove();
  }
  ~TempDatabase() { remove(); }
  const std::string& path() const { return path_; }

 private:
  void remove() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  std::string path_;
};

// A settable clock for lease expiry tests.
struct FakeClock {
  double now = 1.0e9;
  auto function() {
    return [this] { return now; };
  }
};

// A tiny sweep: L_y = 8, L_x = 8 (about 50 disks), t_end = 1 with samples every 0.25,
// so 100 steps and 4 samples per job.
inline nlohmann::json small_sweep(const std::string& name = "small") {
  return nlohmann::json{{"name", name},
                        {"base",
                         {{"phi", 0.85},
                          {"L_y", 8.0},
                          {"aspect", 1.0},
                          {"bin_height", 2.0},
                          {"t_end", 1.0},
                          {"sample_interval", 0.25}}},
                        {"grid", {{"u", {0.1, 0.2}}}},
                        {"seeds", 2}};
}

// A synthetic sample with index `index` of a job with 25 steps per sample.
inline nlohmann::json fake_sample(std::uint64_t index) {
  Sample sample;
  sample.index = index;
  sample.step = 25 * (index + 1);
  sample.time = 0.25 * static_cast<double>(index + 1);
  sample.bin_height = 2.0;
  sample.v_x = {0.0, 0.03, 0.06, 0.1};
  sample.v_y = {0.0, 0.0, 0.0, 0.0};
  sample.dvy2 = {1e-4, 2e-4, 2e-4, 1e-4};
  sample.phi = {0.84, 0.85, 0.86, 0.85};
  sample.shear_stress = 1e-3 * static_cast<double>(index);
  return sample_to_json(sample);
}

inline nlohmann::json fake_samples(std::uint64_t from, std::uint64_t to) {
  nlohmann::json list = nlohmann::json::array();
  for (std::uint64_t i = from; i < to; ++i) list.push_back(fake_sample(i));
  return list;
}

}  // namespace shearflow::testing
