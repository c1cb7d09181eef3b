#include "export.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace shearflow {
namespace {

namespace fs = std::filesystem;

// A small cut system by hand: a row of bottom-wall disks, bulk disks in between, a
// row of top-wall disks; one bulk disk sits outside [0, L_x) to test the wrap.
class ExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    system.box_x = 8.0;
    system.box_y = 15.6;
    system.y_low = -2.8;
    system.periodic_y = false;
    auto add = [&](double x, double y, double diameter, ParticleRole role, double vx) {
      system.x.push_back(x);
      system.y.push_back(y);
      system.vx.push_back(vx);
      system.vy.push_back(0.01 * static_cast<double>(system.x.size()));
      system.fx.push_back(0.0);
      system.fy.push_back(0.0);
      system.omega.push_back(0.0);
      system.torque.push_back(0.0);
      system.diameter.push_back(diameter);
      system.role.push_back(role);
    };
    for (int i = 0; i < 8; ++i) {
      const double diameter = i % 2 ? kLargeDiameter : kSmallDiameter;
      add(i + 0.5, -1.0, diameter, ParticleRole::BottomWall, 0.0);
      add(i + 0.5, 11.0, diameter, ParticleRole::TopWall, 0.364);
    }
    for (int i = 0; i < 8; ++i) {
      for (int row = 0; row < 5; ++row) {
        add(i + 0.25, 1.0 + 2.0 * row, (i + row) % 2 ? kLargeDiameter : kSmallDiameter,
            ParticleRole::Bulk, 0.0);
      }
    }
    system.x[20] = -0.75;  // a bulk disk left of the box: written at 7.25
    system.x[21] = 8.5;    // and one right of it: written at 0.5
  }

  std::string lammps_text() const {
    std::ostringstream out;
    write_lammps_data(out, system);
    return out.str();
  }

  ParticleSystem system;
};

struct DataFile {
  std::map<std::string, std::string> header;  // "atoms" -> "56", "xlo xhi" -> "0 8", ...
  std::vector<std::vector<double>> atoms;     // id type diameter density x y z
  std::vector<std::vector<double>> velocities;
};

std::vector<double> numbers(const std::string& line) {
  std::istringstream in(line);
  std::vector<double> values;
  for (double value; in >> value;) values.push_back(value);
  return values;
}

DataFile parse_data_file(const std::string& text) {
  DataFile file;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // title
  std::vector<std::vector<double>>* section = nullptr;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line.rfind("Atoms", 0) == 0) {
      section = &file.atoms;
    } else if (line == "Velocities") {
      section = &file.velocities;
    } else if (section) {
      section->push_back(numbers(line));
    } else {
      const auto values = numbers(line);
      std::size_t words = 0;
      std::istringstream split(line);
      std::string word, keyword, value_text;
      for (; split >> word; ++words) {
        if (words < values.size()) {
          value_text += (value_text.empty() ? "" : " ") + word;
        } else {
          keyword += (keyword.empty() ? "" : " ") + word;
        }
      }
      file.header[keyword] = value_text;
    }
  }
  return file;
}

TEST_F(ExportTest, LammpsDataHasEveryParticleWithItsType) {
  const DataFile file = parse_data_file(lammps_text());
  EXPECT_EQ(file.header.at("atoms"), "56");
  EXPECT_EQ(file.header.at("atom types"), "6");
  ASSERT_EQ(file.atoms.size(), 56u);
  ASSERT_EQ(file.velocities.size(), 56u);
  std::map<int, int> per_type;
  for (std::size_t i = 0; i < file.atoms.size(); ++i) {
    const auto& atom = file.atoms[i];
    ASSERT_EQ(atom.size(), 7u);
    EXPECT_EQ(atom[0], static_cast<double>(i + 1));
    const int type = static_cast<int>(atom[1]);
    ++per_type[type];
    const bool large = system.diameter[i] == kLargeDiameter;
    const int expected = (system.role[i] == ParticleRole::Bulk         ? 1
                          : system.role[i] == ParticleRole::BottomWall ? 3
                                                                       : 5) +
                         (large ? 1 : 0);
    EXPECT_EQ(type, expected) << "particle " << i;
    EXPECT_EQ(atom[2], system.diameter[i]);
    EXPECT_EQ(atom[6], 0.0);
  }
  EXPECT_EQ(per_type[1] + per_type[2], 40);
  EXPECT_EQ(per_type[3] + per_type[4], 8);
  EXPECT_EQ(per_type[5] + per_type[6], 8);
}

TEST_F(ExportTest, LammpsDataGivesUnitMassUnderVolumetricDensity) {
  for (const auto& atom : parse_data_file(lammps_text()).atoms) {
    const double radius = 0.5 * atom[2];
    EXPECT_NEAR(4.0 / 3.0 * std::numbers::pi * radius * radius * radius * atom[3], 1.0, 1e-14);
  }
}

TEST_F(ExportTest, LammpsDataBoxSpansWallsAndWrapsX) {
  const DataFile file = parse_data_file(lammps_text());
  EXPECT_EQ(numbers(file.header.at("xlo xhi")), (std::vector<double>{0.0, 8.0}));
  EXPECT_EQ(numbers(file.header.at("zlo zhi")), (std::vector<double>{-0.5, 0.5}));
  const auto y_range = numbers(file.header.at("ylo yhi"));
  ASSERT_EQ(y_range.size(), 2u);
  EXPECT_LE(y_range[0], system.y_low);
  EXPECT_GE(y_range[1], system.y_low + system.box_y);
  for (const auto& atom : file.atoms) {
    EXPECT_GE(atom[4], 0.0);
    EXPECT_LT(atom[4], 8.0);
    EXPECT_GT(atom[5] - 0.5 * atom[2], y_range[0]);
    EXPECT_LT(atom[5] + 0.5 * atom[2], y_range[1]);
  }
  EXPECT_NEAR(file.atoms[20][4], 7.25, 1e-12);
  EXPECT_NEAR(file.atoms[21][4], 0.5, 1e-12);
}

TEST_F(ExportTest, LammpsDataCarriesVelocities) {
  const DataFile file = parse_data_file(lammps_text());
  for (std::size_t i = 0; i < file.velocities.size(); ++i) {
    const auto& velocity = file.velocities[i];
    ASSERT_EQ(velocity.size(), 7u);
    EXPECT_EQ(velocity[0], static_cast<double>(i + 1));
    EXPECT_EQ(velocity[1], system.vx[i]);
    EXPECT_EQ(velocity[2], system.vy[i]);
    EXPECT_EQ(velocity[3], 0.0);
  }
}

TEST_F(ExportTest, LammpsDataWrapsXAtTheBoxEdgeIntoTheBox) {
  system.x[22] = -1e-17;  // -1e-17 + L_x rounds to L_x, which is outside [0, L_x)
  const DataFile file = parse_data_file(lammps_text());
  EXPECT_GE(file.atoms[22][4], 0.0);
  EXPECT_LT(file.atoms[22][4], 8.0);
}

TEST_F(ExportTest, ExtendedXyzListsSpeciesRadiusAndVelocity) {
  std::ostringstream out;
  write_extended_xyz(out, system, 12.5);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "56");
  std::string comment;
  std::getline(in, comment);
  EXPECT_NE(comment.find("Lattice=\"8 0 0 0 "), std::string::npos) << comment;
  EXPECT_NE(comment.find("Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3"), std::string::npos);
  EXPECT_NE(comment.find("pbc=\"T F F\""), std::string::npos);
  EXPECT_NE(comment.find("Time=12.5"), std::string::npos);
  std::map<std::string, int> species;
  std::size_t i = 0;
  for (; std::getline(in, line); ++i) {
    std::istringstream fields(line);
    std::string name;
    double x, y, z, radius, vx, vy, vz;
    ASSERT_TRUE(fields >> name >> x >> y >> z >> radius >> vx >> vy >> vz) << line;
    ++species[name];
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 8.0);
    EXPECT_EQ(y, system.y[i]);
    EXPECT_EQ(radius, 0.5 * system.diameter[i]);
    EXPECT_EQ(vx, system.vx[i]);
    EXPECT_EQ(vy, system.vy[i]);
  }
  EXPECT_EQ(i, 56u);
  EXPECT_EQ(species["S"] + species["L"], 40);
  EXPECT_EQ(species["BW"], 8);
  EXPECT_EQ(species["TW"], 8);
}

std::optional<fs::path> find_lmp() {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::istringstream entries(path);
  for (std::string entry; std::getline(entries, entry, ':');) {
    const fs::path candidate = fs::path(entry.empty() ? "." : entry) / "lmp";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

// LAMMPS reads the data file with the counts, types and unit masses it promises.
TEST_F(ExportTest, LammpsReadsTheDataFile) {
  const auto lmp = find_lmp();
  if (!lmp) GTEST_SKIP() << "lmp is not on the PATH";
  std::string pattern = (fs::temp_directory_path() / "shearflow-export-XXXXXX").string();
  ASSERT_NE(mkdtemp(pattern.data()), nullptr);
  const fs::path directory = pattern;
  std::ofstream(directory / "system.data") << lammps_text();
  std::ofstream(directory / "in.read") << "units lj\ndimension 2\natom_style sphere\n"
                                          "boundary p f p\nread_data system.data\n"
                                          "group bulk type 1 2\ngroup walls type 3 4 5 6\n"
                                          "print \"COUNTS $(count(bulk)) $(count(walls))\"\n"
                                          "print \"MASS $(mass(all):%.15f)\"\n";
  const std::string command = "cd '" + directory.string() + "' && OMP_NUM_THREADS=1 '" +
                              lmp->string() + "' -in in.read -log none -nocite > out.txt 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(directory / "out.txt");
  std::stringstream output;
  output << in.rdbuf();
  fs::remove_all(directory);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output.str();
  EXPECT_NE(output.str().find("COUNTS 40 16"), std::string::npos) << output.str();
  const auto mass_at = output.str().find("MASS ");
  ASSERT_NE(mass_at, std::string::npos) << output.str();
  EXPECT_NEAR(std::stod(output.str().substr(mass_at + 5)), 56.0, 1e-9);
}

}  // namespace
}  // namespace shearflow
