// shearflow bench: the paper's standard system timed in our engine and, when `lmp`
// is on the PATH, in LAMMPS on the same prepared configuration, in one invocation.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "export.hpp"
#include "force_compute.hpp"
#include "json/spec_json.hpp"
#include "neighbor_list.hpp"
#include "particle_system.hpp"
#include "simulation.hpp"
#include "spec_file.hpp"

namespace shearflow::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: shearflow bench [--json] [--spec FILE] [--seconds T] [--steps N] [--warmup N]\n"
    "                       [--repeats R] [--max-repeats M] [--spread S] [--seed S]\n"
    "                       [--lammps BINARY] [--workdir DIR] [--check] [--check-steps N]\n"
    "                       [--b_t B]\n"
    "  times the paper's standard system (phi 0.90, u 0.364, b_n 0.0375, L_y 72.7,\n"
    "  L_x/L_y 0.25, default dt), or the spec of FILE, in this engine and in LAMMPS\n"
    "  (pair_style granular, one thread) on the same prepared configuration, alternating\n"
    "  the engines: timed runs of about T seconds each (default 4) after a warm-up of N\n"
    "  steps (default 2000), repeated (at least R = 3, at most M = 10 times) until the\n"
    "  fastest three runs of each engine lie within S (default 0.03) of the fastest, by\n"
    "  wall clock and by CPU time; reports the fastest of each and that spread. Figures\n"
    "  are particle-steps per second, where particles counts every particle in the\n"
    "  system: bulk plus both walls, the same for both engines.\n"
    "  --spec FILE      a spec JSON file (its t_end is ignored); LAMMPS runs it when the\n"
    "                   top wall moves at fixed velocity and no wall vibrates\n"
    "  --steps N        a fixed number of steps per timed run instead of --seconds\n"
    "  --seed S         the seed of the prepared packing (default 1, or the spec's)\n"
    "  --lammps BINARY  LAMMPS executable (default: lmp on the PATH)\n"
    "  --workdir DIR    keep the LAMMPS data, input and log files in DIR\n"
    "  --check          also run both engines for --check-steps steps (default 500)\n"
    "                   from the same configuration and compare their trajectories\n"
    "  --b_t B          dynamic friction: tangential damping b_t (default 0) in both\n"
    "                   engines, LAMMPS' tangential linear_nohistory with x_gamma_t =\n"
    "                   b_t / b_n, no Coulomb limit, fix nve/sphere disc; --check then\n"
    "                   also compares the angular velocities\n";

struct BenchOptions {
  bool json = false;
  std::string spec_file;  // empty: the standard system
  double seconds = 4.0;
  std::uint64_t steps = 0;  // 0: as many as take `seconds`
  std::uint64_t warmup = 2000;
  std::optional<std::uint64_t> seed;
  std::uint64_t repeats = 3;
  std::uint64_t max_repeats = 10;
  double spread = 0.03;
  std::string lammps_binary;  // empty: look for lmp on the PATH
  std::string workdir;        // empty: a temporary directory, removed afterwards
  bool check = false;
  std::uint64_t check_steps = 500;
  double b_t = 0.0;
};

std::uint64_t parse_count(const std::string& flag, const std::string& text, bool allow_zero) {
  std::size_t used = 0;
  unsigned long long value = 0;
  try {
    value = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || text[0] == '-' || (!allow_zero && value == 0)) {
    throw std::invalid_argument(flag + " '" + text + "' is invalid: must be a " +
                                (allow_zero ? "non-negative" : "positive") + " integer");
  }
  return value;
}

double parse_positive(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(flag + " '" + text + "' is invalid: must be a positive number");
  }
  return value;
}

BenchOptions parse_options(int argc, char** argv) {
  BenchOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--json") {
      options.json = true;
    } else if (flag == "--spec") {
      options.spec_file = value();
    } else if (flag == "--seconds") {
      options.seconds = parse_positive(flag, value());
    } else if (flag == "--steps") {
      options.steps = parse_count(flag, value(), false);
    } else if (flag == "--warmup") {
      options.warmup = parse_count(flag, value(), true);
    } else if (flag == "--repeats") {
      options.repeats = parse_count(flag, value(), false);
    } else if (flag == "--max-repeats") {
      options.max_repeats = parse_count(flag, value(), false);
    } else if (flag == "--spread") {
      options.spread = parse_positive(flag, value());
    } else if (flag == "--seed") {
      options.seed = parse_count(flag, value(), true);
    } else if (flag == "--lammps") {
      options.lammps_binary = value();
    } else if (flag == "--workdir") {
      options.workdir = value();
    } else if (flag == "--check") {
      options.check = true;
    } else if (flag == "--check-steps") {
      options.check_steps = parse_count(flag, value(), false);
    } else if (flag == "--b_t") {
      const std::string text = value();
      std::size_t used = 0;
      try {
        options.b_t = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != text.size() || text.empty() || !(options.b_t >= 0.0 && options.b_t <= 10.0)) {
        throw std::invalid_argument("--b_t '" + text + "' is invalid: must be a number in [0, 10]");
      }
    } else {
      throw std::invalid_argument("unknown option '" + flag + "'");
    }
  }
  options.max_repeats = std::max(options.max_repeats, options.repeats);
  return options;
}

// The spec to time: FILE's, or the paper's standard system (Fig. 2): phi 0.90,
// u 0.364, b_n 0.0375, L_y 72.7. t_end far beyond any bench, so that the runs never
// reach it; samples as in a real run (the spec's interval, by default 10 time units),
// so the per-step accumulation and sample output are timed too.
ExperimentSpec bench_spec(const BenchOptions& options) {
  ExperimentSpec spec;
  if (!options.spec_file.empty()) {
    spec = read_spec_file(options.spec_file);
  } else {
    spec.phi = 0.90;
    spec.u = 0.364;
    spec.b_n = 0.0375;
    spec.L_y = 72.7;
    spec.aspect = 0.25;
    spec.seed = 1;
  }
  if (options.seed) spec.seed = *options.seed;
  if (options.b_t > 0.0) spec.b_t = options.b_t;
  spec.t_end = std::min(1e9, 1e9 * spec.dt);
  spec.validate();
  return spec;
}

// Why LAMMPS cannot run `spec` with the bench's input (which drives the top wall at
// fixed velocity), or nullopt when it can.
std::optional<std::string> lammps_unsupported(const ExperimentSpec& spec) {
  if (spec.geometry != Geometry::Planar) return "'geometry' is " + to_string(spec.geometry);
  if (spec.protocol != Protocol::Shear) return "'protocol' is " + to_string(spec.protocol);
  if (spec.mode != DriveMode::Velocity) return "'mode' is " + to_string(spec.mode);
  if (spec.vibrated_wall != VibratedWall::None) {
    return "'vibrated_wall' is " + to_string(spec.vibrated_wall);
  }
  return std::nullopt;
}

// The relative spread of the fastest runs: (fastest - third fastest) / fastest over
// rates (all runs when there are fewer than three).
double spread_of_fastest(std::vector<double> rates) {
  if (rates.size() < 2) return 0.0;
  std::sort(rates.begin(), rates.end(), std::greater<>());
  const double third = rates[std::min<std::size_t>(2, rates.size() - 1)];
  return (rates.front() - third) / rates.front();
}

// The 1-minute load average (the machine is shared), or -1 when unreadable.
double load_average() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  in >> load;
  return in ? load : -1.0;
}

// The LAMMPS executable: the given path, or lmp on the PATH; nullopt when absent.
std::optional<std::string> find_lammps(const std::string& given) {
  if (!given.empty()) {
    if (access(given.c_str(), X_OK) != 0) {
      throw std::invalid_argument("--lammps '" + given + "' is not an executable");
    }
    return given;
  }
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::stringstream entries(path);
  std::string entry;
  while (std::getline(entries, entry, ':')) {
    if (entry.empty()) continue;
    const fs::path candidate = fs::path(entry) / "lmp";
    if (access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) {
      return candidate.string();
    }
  }
  return std::nullopt;
}

// Diameter of LAMMPS atom type 1..6 as written by write_lammps_data.
double type_diameter(int type) {
  return type % 2 == 1 ? kSmallDiameter : kLargeDiameter;
}

// The shortest text that reads back as the same double (0.0375, not 0.037499999999999999).
std::string exact(double value) {
  std::array<char, 32> text{};
  const auto end = std::to_chars(text.data(), text.data() + text.size(), value).ptr;
  return std::string(text.data(), end);
}

struct LammpsRunSpec {
  std::string data_file;
  double u = 0.0;
  double b_n = 0.0;
  double dt = 0.0;
  double skin = 0.0;
  std::vector<std::uint64_t> runs;  // consecutive 'run' commands
  std::uint64_t dump_every = 0;     // 0: no dump; otherwise positions and velocities
  double b_t = 0.0;                 // dynamic friction (0: the frictionless model)
};

// LAMMPS' Coulomb limit mu_t |F_n| of the tangential force, set so high that it never
// acts: our tangential damping has none.
constexpr double kLammpsUnlimitedFriction = 1e12;

// LAMMPS input for the paper's model: Eq. (1) as hooke with k_n = 1/s_ij^2 per type
// pair (F = k_n overlap), Eq. (2) as 'damping velocity' with eta_n = b_n, no
// tangential force (linear_nohistory with zero damping and friction), wall-wall
// pairs excluded, bottom wall frozen, top wall moved at u by fix move. With b_t > 0 the
// tangential damping of contact_law.hpp: linear_nohistory with eta_t = x_gamma_t eta_n =
// b_t (x_gamma_t = b_t / b_n, eta_n = b_n under 'damping velocity'), the same v_t (radii
// R_i) and lever arms (R_i - delta/2), and the bulk integrated with rotation by fix
// nve/sphere disc (I = m r^2 / 2 = m sigma^2 / 8).
std::string lammps_input(const LammpsRunSpec& run) {
  std::ostringstream in;
  in << "# shearflow bench: planar shear of the paper's model in LAMMPS\n"
        "units lj\n"
        "dimension 2\n"
        "atom_style sphere\n"
        "boundary p f p\n"
        "comm_modify vel yes\n"
        "newton on\n"
        "read_data "
     << run.data_file
     << "\n"
        "# mass 1 for every disk, whatever convention read_data uses for 2D density\n"
        "set group all mass 1.0\n"
        "group bulk type 1 2\n"
        "group bottom type 3 4\n"
        "group top type 5 6\n"
        "pair_style granular\n";
  for (int i = 1; i <= 6; ++i) {
    for (int j = i; j <= 6; ++j) {
      const double contact = 0.5 * (type_diameter(i) + type_diameter(j));
      in << "pair_coeff " << i << ' ' << j << " hooke " << exact(1.0 / (contact * contact)) << ' '
         << exact(run.b_n);
      if (run.b_t > 0.0) {
        in << " tangential linear_nohistory " << exact(run.b_t / run.b_n) << ' '
           << exact(kLammpsUnlimitedFriction) << " damping velocity\n";
      } else {
        in << " tangential linear_nohistory 0 0 damping velocity\n";
      }
    }
  }
  in << "neighbor " << exact(run.skin) << " bin\n"
     << "neigh_modify every 1 delay 0 check yes";
  for (int i = 3; i <= 6; ++i) {
    for (int j = i; j <= 6; ++j) in << " exclude type " << i << ' ' << j;
  }
  in << "\n"
        "velocity bottom set 0 0 0\n"
        "velocity top set "
     << exact(run.u)
     << " 0 0\n"
        "fix integrate bulk "
     << (run.b_t > 0.0 ? "nve/sphere disc" : "nve")
     << "\n"
        "fix drive top move linear "
     << exact(run.u)
     << " 0 0\n"
        "fix flat all enforce2d\n"
        "timestep "
     << exact(run.dt) << "\nthermo 0\n";
  if (run.dump_every > 0) {
    in << "dump trajectory all custom " << run.dump_every
       << " trajectory.dump id x y vx vy omegaz\n"
       << "dump_modify trajectory sort id format float %.17g\n";
  }
  for (std::uint64_t steps : run.runs) in << "run " << steps << "\n";
  return in.str();
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
}

std::string tail(const std::string& text, std::size_t characters) {
  return text.size() <= characters ? text : text.substr(text.size() - characters);
}

// Runs `lmp -in INPUT` in `directory` on one thread (OMP_NUM_THREADS=1, no MPI
// launcher), screen output to lammps.out; throws with the output's tail on failure.
void run_lammps(const std::string& binary, const fs::path& directory, const std::string& input) {
  const fs::path screen = directory / "lammps.out";
  const pid_t child = fork();
  if (child < 0) throw std::runtime_error("fork failed: " + std::string(std::strerror(errno)));
  if (child == 0) {
    if (chdir(directory.c_str()) != 0) _exit(126);
    const int fd = open(screen.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) _exit(126);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
    setenv("OMP_NUM_THREADS", "1", 1);
    execl(binary.c_str(), binary.c_str(), "-in", input.c_str(), "-log", "log.lammps", "-nocite",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  while (waitpid(child, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid failed");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("LAMMPS (" + binary + ") failed in " + directory.string() + ":\n" +
                             tail(read_text(screen), 2000));
  }
}

struct LoopTime {
  double seconds = 0.0;      // wall-clock loop time
  double cpu_seconds = 0.0;  // loop time times LAMMPS' "% CPU use"
  std::uint64_t steps = 0;
  std::uint64_t atoms = 0;
};

// Every "Loop time of T on P procs for N steps with M atoms" of a LAMMPS log, with
// the "C% CPU use" line that follows it (LAMMPS: CPU time of the loop / T).
std::vector<LoopTime> parse_loop_times(const std::string& log) {
  static const std::regex pattern(
      R"(Loop time of ([0-9.eE+-]+) on ([0-9]+) procs for ([0-9]+) steps with ([0-9]+) atoms)");
  static const std::regex cpu_use(R"(([0-9.]+)% CPU use)");
  std::vector<LoopTime> loops;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), pattern);
       it != std::sregex_iterator(); ++it) {
    LoopTime loop{std::stod((*it)[1]), 0.0, std::stoull((*it)[3]), std::stoull((*it)[4])};
    std::smatch use;
    const auto after = log.begin() + (it->position() + it->length());
    if (std::regex_search(after, log.end(), use, cpu_use)) {
      loop.cpu_seconds = loop.seconds * std::stod(use[1]) / 100.0;
    }
    loops.push_back(loop);
  }
  return loops;
}

// CPU time of this process (the engine runs on this one thread).
double process_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

// "29 Sep 2021 - Update 2" from the log's first line "LAMMPS (29 Sep 2021 - Update 2)".
std::string parse_lammps_version(const std::string& log) {
  static const std::regex pattern(R"(LAMMPS \(([^)]*)\))");
  std::smatch match;
  return std::regex_search(log, match, pattern) ? match[1].str() : "unknown";
}

// A work directory: the one asked for (kept), or a fresh temporary one (removed).
class WorkDirectory {
 public:
  explicit WorkDirectory(const std::string& requested) {
    if (!requested.empty()) {
      path_ = fs::absolute(requested);
      fs::create_directories(path_);
      return;
    }
    std::string pattern = (fs::temp_directory_path() / "shearflow-bench-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary directory");
    path_ = pattern;
    temporary_ = true;
  }
  ~WorkDirectory() {
    std::error_code ignored;
    if (temporary_) fs::remove_all(path_, ignored);
  }
  WorkDirectory(const WorkDirectory&) = delete;
  WorkDirectory& operator=(const WorkDirectory&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  bool temporary_ = false;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Kinetic energy per bulk particle (mass 1).
double bulk_kinetic_energy(const ParticleSystem& system) {
  double energy = 0.0;
  std::size_t bulk = 0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    if (system.is_wall(i)) continue;
    energy += 0.5 * (system.vx[i] * system.vx[i] + system.vy[i] * system.vy[i]);
    ++bulk;
  }
  return bulk ? energy / static_cast<double>(bulk) : 0.0;
}

struct Frame {
  std::uint64_t step = 0;
  std::vector<double> x, y, vx, vy, omega;  // by particle index (LAMMPS id - 1)
};

// The frames of a LAMMPS 'dump custom ... id x y vx vy omegaz' file, sorted by id.
std::vector<Frame> read_dump(const fs::path& path, std::size_t particles) {
  std::ifstream in(path);
  std::vector<Frame> frames;
  std::string line;
  while (std::getline(in, line)) {
    if (line != "ITEM: TIMESTEP") continue;
    Frame frame;
    in >> frame.step;
    std::getline(in, line);
    std::getline(in, line);  // ITEM: NUMBER OF ATOMS
    std::size_t count = 0;
    in >> count;
    if (count != particles) throw std::runtime_error("LAMMPS dump: unexpected atom count");
    for (int skip = 0; skip < 6; ++skip) std::getline(in, line);  // box bounds, ITEM: ATOMS
    frame.x.resize(count), frame.y.resize(count), frame.vx.resize(count), frame.vy.resize(count);
    frame.omega.resize(count);
    for (std::size_t k = 0; k < count; ++k) {
      std::size_t id = 0;
      in >> id;
      if (id < 1 || id > count) throw std::runtime_error("LAMMPS dump: bad atom id");
      in >> frame.x[id - 1] >> frame.y[id - 1] >> frame.vx[id - 1] >> frame.vy[id - 1] >>
          frame.omega[id - 1];
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

struct CheckRow {
  std::uint64_t step = 0;
  double kinetic_energy_ours = 0.0;
  double kinetic_energy_lammps = 0.0;
  double max_position_difference = 0.0;  // over bulk particles, minimum image in x
  double max_velocity_difference = 0.0;
  double max_omega_difference = 0.0;  // angular velocities (0 = 0 without friction)
  double max_omega = 0.0;             // ours, the scale of the spins compared
};

// Compares one of our states with a LAMMPS frame of the same step.
CheckRow compare(const ParticleSystem& system, const Frame& frame) {
  CheckRow row;
  row.step = frame.step;
  row.kinetic_energy_ours = bulk_kinetic_energy(system);
  double energy = 0.0;
  std::size_t bulk = 0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    if (system.is_wall(i)) continue;
    energy += 0.5 * (frame.vx[i] * frame.vx[i] + frame.vy[i] * frame.vy[i]);
    ++bulk;
    double dx = system.x[i] - frame.x[i];
    dx -= system.box_x * std::round(dx / system.box_x);
    const double dy = system.y[i] - frame.y[i];
    row.max_position_difference = std::max(row.max_position_difference, std::hypot(dx, dy));
    row.max_velocity_difference =
        std::max(row.max_velocity_difference,
                 std::hypot(system.vx[i] - frame.vx[i], system.vy[i] - frame.vy[i]));
    row.max_omega_difference =
        std::max(row.max_omega_difference, std::abs(system.omega[i] - frame.omega[i]));
    row.max_omega = std::max(row.max_omega, std::abs(system.omega[i]));
  }
  row.kinetic_energy_lammps = bulk ? energy / static_cast<double>(bulk) : 0.0;
  return row;
}

struct Restitution {
  std::string pair;  // "small-small", "small-large", "large-large"
  double lammps = 0.0;
  double analytic = 0.0;
};

// Head-on binary collisions in LAMMPS with the bench's pair coefficients: three
// far-apart pairs approaching at relative speed 1; e = separation speed afterwards.
// The analytic value is that of the damped oscillator with m_eff = 1/2, k = 1/s^2:
// e = exp(-gamma pi / omega), gamma = b_n / (2 m_eff), omega^2 = k / m_eff - gamma^2.
std::vector<Restitution> lammps_restitution(const std::string& binary, const fs::path& directory,
                                            const LammpsRunSpec& bench_run) {
  const double diameters[3][2] = {{kSmallDiameter, kSmallDiameter},
                                  {kSmallDiameter, kLargeDiameter},
                                  {kLargeDiameter, kLargeDiameter}};
  ParticleSystem pairs;
  pairs.box_x = 40.0;
  pairs.y_low = 0.0;
  pairs.box_y = 60.0;
  pairs.periodic_y = false;
  pairs.resize(6);
  for (int k = 0; k < 3; ++k) {
    const double contact = 0.5 * (diameters[k][0] + diameters[k][1]);
    for (int m = 0; m < 2; ++m) {
      const int i = 2 * k + m;
      pairs.x[i] = 10.0 + m * (contact + 0.055);  // contact begins mid-step
      pairs.y[i] = 10.0 + 20.0 * k;
      pairs.vx[i] = m == 0 ? 0.5 : -0.5;
      pairs.diameter[i] = diameters[k][m];
    }
  }
  {
    std::ofstream out(directory / "collisions.data", std::ios::binary | std::ios::trunc);
    write_lammps_data(out, pairs);
  }
  LammpsRunSpec run = bench_run;
  run.data_file = "collisions.data";
  run.runs = {1000};  // t = 10: several collision times (~2.2) after contact
  run.dump_every = 1000;
  write_text(directory / "in.collisions", lammps_input(run));
  run_lammps(binary, directory, "in.collisions");
  const std::vector<Frame> frames = read_dump(directory / "trajectory.dump", pairs.size());
  if (frames.empty()) throw std::runtime_error("LAMMPS collisions: no dump frame");
  const Frame& last = frames.back();
  const char* names[3] = {"small-small", "small-large", "large-large"};
  std::vector<Restitution> result;
  for (int k = 0; k < 3; ++k) {
    const double contact = 0.5 * (diameters[k][0] + diameters[k][1]);
    const double gamma = bench_run.b_n;  // b_n / (2 m_eff), m_eff = 1/2
    const double omega = std::sqrt(2.0 / (contact * contact) - gamma * gamma);
    result.push_back({names[k], last.vx[2 * k + 1] - last.vx[2 * k],
                      std::exp(-gamma * std::numbers::pi / omega)});
  }
  return result;
}

// The timed runs of one engine: steps, wall-clock and CPU seconds of each.
struct TimedRuns {
  std::vector<std::uint64_t> steps;
  std::vector<double> seconds, cpu_seconds;

  void add(std::uint64_t run_steps, double run_seconds, double run_cpu_seconds) {
    steps.push_back(run_steps);
    seconds.push_back(run_seconds);
    cpu_seconds.push_back(run_cpu_seconds);
  }
  // Particle-steps per second of each run, by wall clock or by CPU time.
  std::vector<double> rates(std::size_t particles, bool cpu) const {
    std::vector<double> result;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const double time = cpu ? cpu_seconds[k] : seconds[k];
      if (time > 0.0) {
        result.push_back(static_cast<double>(particles) * static_cast<double>(steps[k]) / time);
      }
    }
    return result;
  }
  double best(std::size_t particles, bool cpu) const {
    const std::vector<double> all = rates(particles, cpu);
    return all.empty() ? 0.0 : *std::max_element(all.begin(), all.end());
  }
  double spread(std::size_t particles, bool cpu) const {
    return spread_of_fastest(rates(particles, cpu));
  }
};

struct BenchResult {
  std::size_t particles = 0, bulk = 0, bottom_wall = 0, top_wall = 0;
  double prepare_seconds = 0.0;
  TimedRuns ours, lammps;
  std::uint64_t samples = 0;
  std::uint64_t neighbor_builds = 0;  // during our timed runs
  std::optional<std::string> lammps_binary;
  std::optional<std::string> lammps_skipped;  // why LAMMPS did not run
  std::string lammps_version;
  std::vector<CheckRow> check;
  std::vector<Restitution> restitution;
};

}  // namespace

int bench_command(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  }
  BenchOptions options;
  try {
    options = parse_options(argc, argv);
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "shearflow bench: %s\n%s", error.what(), kUsage);
    return 2;
  }

  ExperimentSpec spec;
  try {
    spec = bench_spec(options);
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "shearflow bench: %s\n", error.what());
    return 2;
  }
  BenchResult result;
  result.lammps_binary = find_lammps(options.lammps_binary);
  result.lammps_skipped = lammps_unsupported(spec);
  if (!result.lammps_binary && !result.lammps_skipped) {
    result.lammps_skipped = "no lmp on the PATH (install the Debian package lammps)";
  }
  if (result.lammps_skipped) result.lammps_binary.reset();
  const WorkDirectory workdir(options.workdir);
  const double load_before = load_average();
  const std::string system_name =
      options.spec_file.empty() ? "standard system" : "spec " + options.spec_file;

  if (!options.json) std::fprintf(stderr, "preparing the %s ...\n", system_name.c_str());
  const auto prepare_start = std::chrono::steady_clock::now();
  Simulation simulation(spec);
  result.prepare_seconds = seconds_since(prepare_start);
  const ParticleSystem& system = simulation.system();
  result.particles = system.size();
  result.bulk = system.count(ParticleRole::Bulk);
  result.bottom_wall = system.count(ParticleRole::BottomWall);
  result.top_wall = system.count(ParticleRole::TopWall);

  const std::string data_file = "bench.data";
  {
    std::ofstream out(workdir.path() / data_file, std::ios::binary | std::ios::trunc);
    write_lammps_data(out, system);
    out.close();
    if (!out) throw std::runtime_error("cannot write the LAMMPS data file");
  }
  LammpsRunSpec lammps_run{data_file, spec.u, spec.b_n, spec.dt, NeighborList::skin_for(spec.dt),
                           {},        0,      spec.b_t};
  const SampleSink count_samples = [&](const Sample&) { ++result.samples; };

  // Physics check: both engines from the same configuration, compared every 50 steps.
  if (options.check && result.lammps_binary) {
    const std::uint64_t every = std::min<std::uint64_t>(50, options.check_steps);
    LammpsRunSpec check_run = lammps_run;
    check_run.runs = {options.check_steps};
    check_run.dump_every = every;
    write_text(workdir.path() / "in.check", lammps_input(check_run));
    run_lammps(*result.lammps_binary, workdir.path(), "in.check");
    const std::vector<Frame> frames = read_dump(workdir.path() / "trajectory.dump", system.size());
    std::map<std::uint64_t, const Frame*> by_step;
    for (const Frame& frame : frames) by_step[frame.step] = &frame;
    if (by_step.count(0)) result.check.push_back(compare(system, *by_step[0]));
    result.restitution = lammps_restitution(*result.lammps_binary, workdir.path(), lammps_run);
    for (std::uint64_t done = 0; done < options.check_steps;) {
      const std::uint64_t chunk = std::min(every, options.check_steps - done);
      done += simulation.advance(chunk, count_samples);
      if (by_step.count(done)) result.check.push_back(compare(system, *by_step[done]));
    }
  }

  // The warm-up, which also sizes our timed runs to about `seconds` each.
  const auto warmup_start = std::chrono::steady_clock::now();
  simulation.advance(options.warmup, count_samples);
  const double warmup_seconds = seconds_since(warmup_start);
  std::uint64_t steps = options.steps;
  if (steps == 0) {
    const double steps_per_second =
        options.warmup > 0 && warmup_seconds > 0.0 ? options.warmup / warmup_seconds : 1e4;
    steps = std::max<std::uint64_t>(100, std::llround(options.seconds * steps_per_second));
  }
  // LAMMPS' first run is a tenth as long (about ten times slower), later ones sized
  // from the last; runs shorter than half of `seconds` only size the next one.
  std::uint64_t lammps_steps =
      options.steps ? options.steps : std::max<std::uint64_t>(100, steps / 10);

  // The engines alternate, so that a load spike on a shared machine hits both alike;
  // each repeat of ours continues the trajectory, each of LAMMPS starts afresh from
  // the prepared configuration with its own warm-up.
  result.samples = 0;
  const std::uint64_t builds_before = simulation.neighbor_builds();
  auto settled = [&]() {
    const TimedRuns* engines[2] = {&result.ours, &result.lammps};
    for (const TimedRuns* runs : engines) {
      if (runs == &result.lammps && !result.lammps_binary) continue;
      if (runs->steps.size() < options.repeats) return false;
      for (const bool cpu : {false, true}) {
        if (runs->spread(result.particles, cpu) > options.spread) return false;
      }
    }
    return true;
  };
  for (std::uint64_t repeat = 0; repeat < 2 * options.max_repeats && !settled(); ++repeat) {
    if (result.ours.steps.size() < options.max_repeats) {
      const double cpu_start = process_cpu_seconds();
      const auto start = std::chrono::steady_clock::now();
      const std::uint64_t taken = simulation.advance(steps, count_samples);
      const double seconds = seconds_since(start);
      result.ours.add(steps, seconds, process_cpu_seconds() - cpu_start);
      if (taken != steps) throw std::logic_error("bench: the engine stopped early");
    }
    if (!result.lammps_binary || result.lammps.steps.size() >= options.max_repeats) {
      if (result.ours.steps.size() >= options.max_repeats) break;
      continue;
    }
    if (!options.json) {
      std::fprintf(stderr, "running LAMMPS (%s), %llu steps ...\n", result.lammps_binary->c_str(),
                   static_cast<unsigned long long>(lammps_steps));
    }
    lammps_run.runs = {options.warmup, lammps_steps};
    if (options.warmup == 0) lammps_run.runs = {lammps_steps};
    write_text(workdir.path() / "in.bench", lammps_input(lammps_run));
    run_lammps(*result.lammps_binary, workdir.path(), "in.bench");
    const std::string log = read_text(workdir.path() / "log.lammps");
    const std::vector<LoopTime> loops = parse_loop_times(log);
    if (loops.empty() || loops.back().steps != lammps_steps ||
        loops.back().atoms != result.particles) {
      throw std::runtime_error("LAMMPS log: no loop time for " + std::to_string(lammps_steps) +
                               " steps with " + std::to_string(result.particles) + " atoms");
    }
    result.lammps_version = parse_lammps_version(log);
    const LoopTime& loop = loops.back();
    if (options.steps || loop.seconds >= 0.5 * options.seconds) {
      result.lammps.add(lammps_steps, loop.seconds, loop.cpu_seconds);
    }
    if (!options.steps && loop.seconds > 0.0) {
      lammps_steps = std::max<std::uint64_t>(
          100, std::llround(options.seconds * static_cast<double>(lammps_steps) / loop.seconds));
    }
  }
  result.neighbor_builds = simulation.neighbor_builds() - builds_before;
  const double load_after = load_average();
  const std::size_t n = result.particles;
  const std::uint64_t timed_steps = steps * result.ours.steps.size();
  result.samples /= std::max<std::size_t>(1, result.ours.steps.size());

  const double ours = result.ours.best(n, false);
  const double ours_cpu = result.ours.best(n, true);
  std::optional<double> theirs, ratio, theirs_cpu, ratio_cpu;
  if (result.lammps_binary && !result.lammps.steps.empty()) {
    theirs = result.lammps.best(n, false);
    ratio = ours / *theirs;
    if (result.lammps.best(n, true) > 0.0) {
      theirs_cpu = result.lammps.best(n, true);
      ratio_cpu = ours_cpu / *theirs_cpu;
    }
  }
  const double best_seconds =
      *std::min_element(result.ours.seconds.begin(), result.ours.seconds.end());

  if (options.json) {
    auto nullable = [](const std::optional<double>& value) {
      return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
    };
    auto spread_or_null = [&](const TimedRuns& runs, bool cpu) {
      return runs.steps.empty() ? nlohmann::json(nullptr) : nlohmann::json(runs.spread(n, cpu));
    };
    nlohmann::json report = {
        {"system", system_name},
        {"spec", spec_to_json(spec)},
        {"particle_steps_per_second", ours},
        {"lammps_particle_steps_per_second", nullable(theirs)},
        {"ratio", nullable(ratio)},
        {"cpu_particle_steps_per_second", ours_cpu},
        {"lammps_cpu_particle_steps_per_second", nullable(theirs_cpu)},
        {"cpu_ratio", nullable(ratio_cpu)},
        {"spread", result.ours.spread(n, false)},
        {"cpu_spread", result.ours.spread(n, true)},
        {"lammps_spread", spread_or_null(result.lammps, false)},
        {"lammps_cpu_spread", spread_or_null(result.lammps, true)},
        {"spread_definition", "(fastest - third fastest) / fastest, over the timed runs' rates"},
        {"particles", n},
        {"particles_counted", "all: bulk + bottom wall + top wall"},
        {"bulk_particles", result.bulk},
        {"bottom_wall_particles", result.bottom_wall},
        {"top_wall_particles", result.top_wall},
        {"steps", steps},
        {"lammps_steps_each", result.lammps.steps},
        {"warmup_steps", options.warmup},
        {"dt", spec.dt},
        {"neighbor_skin", NeighborList::skin_for(spec.dt)},
        {"b_t", spec.b_t},
        {"neighbor_builds_per_1000_steps",
         timed_steps ? 1000.0 * static_cast<double>(result.neighbor_builds) / timed_steps : 0.0},
        {"force_kernel", to_string(ForceCompute::best_kernel())},
        {"sample_interval", spec.sample_interval},
        {"observation_interval", spec.observation_interval},
        {"spec", spec_to_json(spec)},
        {"samples_per_timed_run", result.samples},
        {"seed", spec.seed},
        {"prepare_seconds", result.prepare_seconds},
        {"repeats", result.ours.steps.size()},
        {"lammps_repeats", result.lammps.steps.size()},
        {"seconds", best_seconds},
        {"lammps_seconds", result.lammps.seconds.empty()
                               ? nlohmann::json(nullptr)
                               : nlohmann::json(*std::min_element(result.lammps.seconds.begin(),
                                                                  result.lammps.seconds.end()))},
        {"seconds_each", result.ours.seconds},
        {"lammps_seconds_each", result.lammps.seconds},
        {"cpu_seconds_each", result.ours.cpu_seconds},
        {"lammps_cpu_seconds_each", result.lammps.cpu_seconds},
        {"load_average_before", load_before},
        {"load_average_after", load_after},
        {"lammps_version",
         result.lammps_binary ? nlohmann::json(result.lammps_version) : nlohmann::json(nullptr)},
        {"lammps_skipped",
         result.lammps_skipped ? nlohmann::json(*result.lammps_skipped) : nlohmann::json(nullptr)},
    };
    if (!result.check.empty()) {
      nlohmann::json rows = nlohmann::json::array();
      for (const CheckRow& row : result.check) {
        rows.push_back({{"step", row.step},
                        {"kinetic_energy", row.kinetic_energy_ours},
                        {"lammps_kinetic_energy", row.kinetic_energy_lammps},
                        {"max_position_difference", row.max_position_difference},
                        {"max_velocity_difference", row.max_velocity_difference},
                        {"max_omega_difference", row.max_omega_difference},
                        {"max_omega", row.max_omega}});
      }
      report["check"] = rows;
      nlohmann::json restitution = nlohmann::json::object();
      for (const Restitution& row : result.restitution) {
        restitution[row.pair] = {{"lammps", row.lammps}, {"analytic", row.analytic}};
      }
      report["lammps_restitution"] = restitution;
    }
    std::printf("%s\n", report.dump(2).c_str());
    return 0;
  }

  std::printf(
      "%s: %zu particles (%zu bulk, %zu bottom wall, %zu top wall), "
      "dt %g, skin %g, sample interval %g, force kernel %s\n",
      system_name.c_str(), result.particles, result.bulk, result.bottom_wall, result.top_wall,
      spec.dt, NeighborList::skin_for(spec.dt), spec.sample_interval,
      to_string(ForceCompute::best_kernel()));
  std::printf(
      "prepared in %.2f s; %zu timed runs of %llu steps after %llu warm-up steps; "
      "%.2f neighbour builds per 1000 steps; load average %.2f before, %.2f after\n",
      result.prepare_seconds, result.ours.steps.size(), static_cast<unsigned long long>(steps),
      static_cast<unsigned long long>(options.warmup),
      timed_steps ? 1000.0 * static_cast<double>(result.neighbor_builds) / timed_steps : 0.0,
      load_before, load_after);
  std::printf(
      "particle-steps/s counts all particles (bulk + walls) in both engines; the fastest\n"
      "run of each; spread = (fastest - third fastest) / fastest\n");
  std::printf(
      "shearflow: %10.4g particle-steps/s wall clock (spread %.3f), %10.4g by CPU time "
      "(spread %.3f)\n",
      ours, result.ours.spread(n, false), ours_cpu, result.ours.spread(n, true));
  if (theirs) {
    std::printf(
        "LAMMPS:    %10.4g particle-steps/s wall clock (spread %.3f), %10.4g by CPU time "
        "(spread %.3f); LAMMPS %s, 1 thread, %zu runs\n",
        *theirs, result.lammps.spread(n, false), theirs_cpu.value_or(0.0),
        result.lammps.spread(n, true), result.lammps_version.c_str(), result.lammps.steps.size());
    std::printf("ratio:     %.2f wall clock", *ratio);
    if (ratio_cpu) std::printf(", %.2f by CPU time", *ratio_cpu);
    std::printf("\n");
  } else {
    std::printf("LAMMPS:    skipped: %s\n",
                result.lammps_skipped ? result.lammps_skipped->c_str() : "no run long enough");
  }
  if (!result.check.empty()) {
    std::printf("\ntrajectory check from the same configuration:\n");
    std::printf("b_t %g\n", spec.b_t);
    std::printf("%8s %14s %14s %12s %12s %12s %12s\n", "step", "KE/bulk ours", "KE/bulk LAMMPS",
                "max |dr|", "max |dv|", "max |domega|", "max |omega|");
    for (const CheckRow& row : result.check) {
      std::printf("%8llu %14.8g %14.8g %12.3g %12.3g %12.3g %12.3g\n",
                  static_cast<unsigned long long>(row.step), row.kinetic_energy_ours,
                  row.kinetic_energy_lammps, row.max_position_difference,
                  row.max_velocity_difference, row.max_omega_difference, row.max_omega);
    }
    std::printf("\nLAMMPS binary collisions (relative speed 1, b_n %g):\n", spec.b_n);
    for (const Restitution& row : result.restitution) {
      std::printf("  %-12s e = %.5f (damped oscillator %.5f)\n", row.pair.c_str(), row.lammps,
                  row.analytic);
    }
  } else if (options.check) {
    std::printf("trajectory check skipped: LAMMPS %s\n",
                result.lammps_skipped ? result.lammps_skipped->c_str() : "is missing");
  }
  if (!options.workdir.empty()) {
    std::printf("LAMMPS files kept in %s\n", workdir.path().c_str());
  }
  return 0;
}

}  // namespace shearflow::cli
