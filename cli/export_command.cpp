// shearflow export: the prepared configuration of a spec (or the state of one of its
// checkpoints) as a LAMMPS data file or an extended XYZ frame.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "export.hpp"
#include "json/spec_json.hpp"
#include "simulation.hpp"

namespace shearflow::cli {
namespace {

constexpr const char* kUsage =
    "usage: shearflow export --spec SPEC.json --format lammps|xyz --out FILE\n"
    "                        [--checkpoint FILE]\n"
    "  writes the prepared packing of SPEC (walls cut, before the first step), or with\n"
    "  --checkpoint the state saved in FILE (a checkpoint of SPEC's trajectory):\n"
    "  lammps  LAMMPS data file, atom_style sphere, types 1/2 small/large bulk,\n"
    "          3/4 bottom wall (Couette: inner ring), 5/6 top wall (outer ring)\n"
    "  xyz     extended XYZ frame for OVITO (species S, L, BW, TW; Couette IR, OR)\n";

enum class ExportFormat { Lammps, Xyz };

struct ExportOptions {
  std::string spec_path;
  std::string out_path;
  std::string checkpoint_path;
  ExportFormat format = ExportFormat::Lammps;
  bool format_given = false;
};

ExportFormat parse_format(const std::string& text) {
  if (text == "lammps") return ExportFormat::Lammps;
  if (text == "xyz") return ExportFormat::Xyz;
  throw std::invalid_argument("--format '" + text + "' is invalid: must be lammps or xyz");
}

// Reads the flags; throws std::invalid_argument naming the flag that is wrong.
ExportOptions parse_options(int argc, char** argv) {
  ExportOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--spec") {
      options.spec_path = value();
    } else if (flag == "--out") {
      options.out_path = value();
    } else if (flag == "--checkpoint") {
      options.checkpoint_path = value();
    } else if (flag == "--format") {
      options.format = parse_format(value());
      options.format_given = true;
    } else {
      throw std::invalid_argument("unknown option '" + flag + "'");
    }
  }
  if (options.spec_path.empty()) throw std::invalid_argument("--spec SPEC.json is required");
  if (!options.format_given) throw std::invalid_argument("--format lammps|xyz is required");
  if (options.out_path.empty()) throw std::invalid_argument("--out FILE is required");
  return options;
}

ExperimentSpec read_spec(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open spec file '" + path + "'");
  nlohmann::json object;
  try {
    object = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& error) {
    throw std::invalid_argument("spec file '" + path + "' is not valid JSON: " + error.what());
  }
  return spec_from_json(object);
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read checkpoint '" + path + "'");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

int export_command(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  }
  ExportOptions options;
  try {
    options = parse_options(argc, argv);
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "shearflow export: %s\n%s", error.what(), kUsage);
    return 2;
  }

  const ExperimentSpec spec = read_spec(options.spec_path);
  const Simulation simulation = options.checkpoint_path.empty()
                                    ? Simulation(spec)
                                    : Simulation::resume(spec, read_file(options.checkpoint_path));
  std::ofstream out(options.out_path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot create '" + options.out_path + "'");
  if (options.format == ExportFormat::Lammps) {
    write_lammps_data(out, simulation.system());
  } else {
    write_extended_xyz(out, simulation.system(), simulation.time());
  }
  out.close();
  if (!out) throw std::runtime_error("writing '" + options.out_path + "' failed");

  const ParticleSystem& system = simulation.system();
  std::fprintf(stderr,
               "wrote %s at t = %g: %zu particles (%zu bulk, %zu bottom wall or inner ring, %zu "
               "top wall or outer ring)\n",
               options.out_path.c_str(), simulation.time(), system.size(),
               system.count(ParticleRole::Bulk),
               system.count(ParticleRole::BottomWall) + system.count(ParticleRole::InnerRing),
               system.count(ParticleRole::TopWall) + system.count(ParticleRole::OuterRing));
  return 0;
}

}  // namespace shearflow::cli
