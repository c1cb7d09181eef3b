// Every sweep file the project ships (examples/) is one the server accepts: a file the
// server refuses (a bad key, a name over 200 characters) fails here, not at submit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sweep_expansion.hpp"

namespace shearflow {
namespace {

namespace fs = std::filesystem;

TEST(ExampleSweeps, EveryShippedSweepFileExpandsWithoutError) {
  int files = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(fs::path(SHEARFLOW_SOURCE_DIR) / "examples")) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    const nlohmann::json request = nlohmann::json::parse(in);
    if (!request.contains("base")) continue;  // a spec, not a sweep
    ++files;
    try {
      const ExpandedSweep sweep = expand_sweep(request);
      EXPECT_FALSE(sweep.jobs.empty()) << entry.path();
    } catch (const std::exception& error) {
      ADD_FAILURE() << entry.path() << ": " << error.what();
    }
  }
  EXPECT_GE(files, 16);  // examples/paper alone holds 18
}

}  // namespace
}  // namespace shearflow
