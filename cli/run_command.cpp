// shearflow run: one experiment on this machine, samples to DIR/samples.jsonl.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "json/spec_json.hpp"
#include "particle_system.hpp"
#include "simulation.hpp"
#include "spec_file.hpp"

namespace shearflow::cli {
namespace {

struct RunOptions {
  std::string spec_path;
  std::string out_dir;
  std::string resume_path;
  double checkpoint_interval = 300.0;  // wall-clock seconds between checkpoints
};

RunOptions parse_run_options(int argc, char** argv) {
  RunOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("flag " + flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--spec")
      options.spec_path = value();
    else if (flag == "--out")
      options.out_dir = value();
    else if (flag == "--resume")
      options.resume_path = value();
    else if (flag == "--checkpoint-interval")
      options.checkpoint_interval = std::stod(value());
    else
      throw std::invalid_argument("unknown flag '" + flag + "'");
  }
  if (options.spec_path.empty()) throw std::invalid_argument("--spec SPEC.json is required");
  if (options.out_dir.empty()) throw std::invalid_argument("--out DIR is required");
  return options;
}

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read checkpoint '" + path + "'");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Writes the checkpoint next to its final name, then renames it into place.
void write_checkpoint(const std::filesystem::path& dir, const Simulation& simulation) {
  const auto bytes = simulation.checkpoint();
  const auto final_path = dir / "checkpoint.bin";
  const auto temporary = dir / "checkpoint.bin.tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
  }
  std::filesystem::rename(temporary, final_path);
}

void print_progress(const Simulation& simulation, double elapsed, std::uint64_t steps_run) {
  const double rate = elapsed > 0 ? steps_run / elapsed : 0.0;
  const double remaining = static_cast<double>(simulation.total_steps() - simulation.step());
  std::fprintf(stderr, "\r  t = %.1f / %.1f  step %llu  %.0f steps/s  ETA %.0f s   ",
               simulation.time(), simulation.spec().t_end,
               static_cast<unsigned long long>(simulation.step()), rate,
               rate > 0 ? remaining / rate : 0.0);
}

}  // namespace

int run_command(int argc, char** argv) {
  const RunOptions options = parse_run_options(argc, argv);
  const ExperimentSpec spec = read_spec_file(options.spec_path);
  const std::filesystem::path out_dir(options.out_dir);
  std::filesystem::create_directories(out_dir);

  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  std::fprintf(stderr, "shearflow run: preparing phi = %g, seed = %llu ...\n", spec.phi,
               static_cast<unsigned long long>(spec.seed));
  Simulation simulation = options.resume_path.empty()
                              ? Simulation(spec)
                              : Simulation::resume(spec, read_bytes(options.resume_path));
  std::fprintf(stderr, "  %zu particles, starting at t = %g\n", simulation.system().size(),
               simulation.time());

  // A resumed run appends to the samples already written before the checkpoint.
  const auto samples_path = out_dir / "samples.jsonl";
  std::ofstream samples(samples_path,
                        options.resume_path.empty() ? std::ios::trunc : std::ios::app);
  if (!samples) throw std::runtime_error("cannot write " + samples_path.string());
  const SampleSink sink = [&](const Sample& sample) {
    samples << sample_to_json(sample).dump() << '\n';
  };

  const auto run_started = Clock::now();
  auto last_checkpoint = run_started;
  auto last_progress = run_started;
  const std::uint64_t first_step = simulation.step();
  while (!simulation.finished()) {
    simulation.advance(2000, sink);
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_progress).count() > 1.0) {
      print_progress(simulation, std::chrono::duration<double>(now - run_started).count(),
                     simulation.step() - first_step);
      last_progress = now;
    }
    if (std::chrono::duration<double>(now - last_checkpoint).count() >
        options.checkpoint_interval) {
      samples.flush();
      write_checkpoint(out_dir, simulation);
      last_checkpoint = now;
    }
  }
  samples.flush();
  write_checkpoint(out_dir, simulation);
  const double total = std::chrono::duration<double>(Clock::now() - started).count();
  std::fprintf(stderr, "\n  done: %llu samples in %s, checkpoint %s (%.1f s)\n",
               static_cast<unsigned long long>(simulation.samples_done()), samples_path.c_str(),
               (out_dir / "checkpoint.bin").c_str(), total);
  if (simulation.decision() != RunDecision::Open) {
    std::fprintf(stderr, "  decided at t = %g of t_end %g: %s (end_at decided)\n",
                 simulation.time(), simulation.spec().t_end,
                 to_string(simulation.decision()).c_str());
  }
  return 0;
}

}  // namespace shearflow::cli
