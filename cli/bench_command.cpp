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
#include "neighbor_list.hpp"
#include "particle_system.hpp"
#include "simulation.hpp"

namespace shearflow::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: shearflow bench [--json] [--steps N] [--warmup N] [--repeats R] [--seed S]\n"
    "                       [--lammps BINARY] [--workdir DIR] [--check] [--check-steps N]\n"
    "                       [--b_t B]\n"
    "  times N steps (default 20000, after a warm-up of 2000) of the paper's standard\n"
    "  system (phi 0.90, u 0.364, b_n 0.0375, L_y 72.7, L_x/L_y 0.25, default dt) in\n"
    "  this engine and in LAMMPS (pair_style granular, one thread) on the same prepared\n"
    "  configuration, R times each (default 3), alternating the engines, and reports the\n"
    "  fastest of each. Figures are particle-steps per second, where particles counts\n"
    "  every particle in the system: bulk plus both walls, the same for both engines.\n"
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
  std::uint64_t steps = 20000;
  std::uint64_t warmup = 2000;
  std::uint64_t seed = 1;
  std::uint64_t repeats = 3;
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
    } else if (flag == "--steps") {
      options.steps = parse_count(flag, value(), false);
    } else if (flag == "--warmup") {
      options.warmup = parse_count(flag, value(), true);
    } else if (flag == "--repeats") {
      options.repeats = parse_count(flag, value(), false);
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
  return options;
}

// The paper's standard system (Fig. 2): phi 0.90, u 0.364, b_n 0.0375, L_y 72.7.
ExperimentSpec standard_spec(const BenchOptions& options) {
  ExperimentSpec spec;
  spec.phi = 0.90;
  spec.u = 0.364;
  spec.b_n = 0.0375;
  spec.L_y = 72.7;
  spec.aspect = 0.25;
  spec.seed = options.seed;
  spec.b_t = options.b_t;
  // Samples as in a real run: the default interval (10 time units, 1000 steps at
  // the default dt), so the per-step accumulation and sample output are timed too.
  const std::uint64_t all_steps =
      options.check_steps * options.check + options.warmup + options.repeats * options.steps;
  spec.t_end = static_cast<double>(all_steps + 1) * spec.dt;
  spec.validate();
  return spec;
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

struct BenchResult {
  std::size_t particles = 0, bulk = 0, bottom_wall = 0, top_wall = 0;
  double prepare_seconds = 0.0;
  std::vector<double> seconds;  // one per repeat
  std::vector<double> cpu_seconds;
  std::uint64_t samples = 0;
  std::optional<std::string> lammps_binary;
  std::string lammps_version;
  std::vector<double> lammps_seconds;  // LAMMPS' loop time, one per repeat
  std::vector<double> lammps_cpu_seconds;
  std::vector<CheckRow> check;
  std::vector<Restitution> restitution;
};

double particle_steps_per_second(std::size_t particles, std::uint64_t steps, double seconds) {
  return static_cast<double>(particles) * static_cast<double>(steps) / seconds;
}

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

  const ExperimentSpec spec = standard_spec(options);
  BenchResult result;
  result.lammps_binary = find_lammps(options.lammps_binary);
  const WorkDirectory workdir(options.workdir);

  if (!options.json) std::fprintf(stderr, "preparing the standard system ...\n");
  const auto prepare_start = std::chrono::steady_clock::now();
  Simulation simulation(spec);
  result.prepare_seconds = seconds_since(prepare_start);
  const ParticleSystem& system = simulation.system();
  result.particles = system.size();
  result.bulk = system.count(ParticleRole::Bulk);
  result.bottom_wall = system.count(ParticleRole::BottomWall);
  result.top_wall = system.count(ParticleRole::TopWall);

  const std::string data_file = "standard.data";
  {
    std::ofstream out(workdir.path() / data_file, std::ios::binary | std::ios::trunc);
    write_lammps_data(out, system);
    out.close();
    if (!out) throw std::runtime_error("cannot write the LAMMPS data file");
  }
  LammpsRunSpec lammps_run{data_file, spec.u, spec.b_n, spec.dt, NeighborList::kDefaultSkin,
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

  // The engines alternate, so that a load spike on a shared machine hits both alike;
  // each repeat of ours continues the trajectory, each of LAMMPS starts afresh from
  // the prepared configuration with its own warm-up.
  simulation.advance(options.warmup, count_samples);
  result.samples = 0;
  lammps_run.runs = {options.warmup, options.steps};
  if (options.warmup == 0) lammps_run.runs = {options.steps};
  if (result.lammps_binary) write_text(workdir.path() / "in.bench", lammps_input(lammps_run));
  for (std::uint64_t repeat = 0; repeat < options.repeats; ++repeat) {
    const double cpu_start = process_cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    const std::uint64_t taken = simulation.advance(options.steps, count_samples);
    result.seconds.push_back(seconds_since(start));
    result.cpu_seconds.push_back(process_cpu_seconds() - cpu_start);
    if (taken != options.steps) throw std::logic_error("bench: the engine stopped early");
    if (!result.lammps_binary) continue;
    if (!options.json) {
      std::fprintf(stderr, "running LAMMPS (%s), repeat %llu ...\n", result.lammps_binary->c_str(),
                   static_cast<unsigned long long>(repeat + 1));
    }
    run_lammps(*result.lammps_binary, workdir.path(), "in.bench");
    const std::string log = read_text(workdir.path() / "log.lammps");
    const std::vector<LoopTime> loops = parse_loop_times(log);
    if (loops.empty() || loops.back().steps != options.steps ||
        loops.back().atoms != result.particles) {
      throw std::runtime_error("LAMMPS log: no loop time for " + std::to_string(options.steps) +
                               " steps with " + std::to_string(result.particles) + " atoms");
    }
    result.lammps_seconds.push_back(loops.back().seconds);
    result.lammps_cpu_seconds.push_back(loops.back().cpu_seconds);
    result.lammps_version = parse_lammps_version(log);
  }
  result.samples /= options.repeats;

  const double best_seconds = *std::min_element(result.seconds.begin(), result.seconds.end());
  const double ours = particle_steps_per_second(result.particles, options.steps, best_seconds);
  std::optional<double> theirs, ratio;
  double best_lammps_seconds = 0.0;
  if (result.lammps_binary) {
    best_lammps_seconds =
        *std::min_element(result.lammps_seconds.begin(), result.lammps_seconds.end());
    theirs = particle_steps_per_second(result.particles, options.steps, best_lammps_seconds);
    ratio = ours / *theirs;
  }
  // The same from CPU time, which a busy shared machine disturbs less than wall time.
  auto fastest = [](const std::vector<double>& values) {
    return *std::min_element(values.begin(), values.end());
  };
  const double ours_cpu =
      particle_steps_per_second(result.particles, options.steps, fastest(result.cpu_seconds));
  std::optional<double> theirs_cpu, ratio_cpu;
  if (result.lammps_binary && fastest(result.lammps_cpu_seconds) > 0.0) {
    theirs_cpu = particle_steps_per_second(result.particles, options.steps,
                                           fastest(result.lammps_cpu_seconds));
    ratio_cpu = ours_cpu / *theirs_cpu;
  }

  if (options.json) {
    auto nullable = [](const std::optional<double>& value) {
      return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
    };
    nlohmann::json report = {
        {"particle_steps_per_second", ours},
        {"lammps_particle_steps_per_second", nullable(theirs)},
        {"ratio", nullable(ratio)},
        {"particles", result.particles},
        {"particles_counted", "all: bulk + bottom wall + top wall"},
        {"bulk_particles", result.bulk},
        {"bottom_wall_particles", result.bottom_wall},
        {"top_wall_particles", result.top_wall},
        {"steps", options.steps},
        {"warmup_steps", options.warmup},
        {"dt", spec.dt},
        {"neighbor_skin", NeighborList::kDefaultSkin},
        {"b_t", spec.b_t},
        {"sample_interval", spec.sample_interval},
        {"samples_per_timed_run", result.samples},
        {"seed", spec.seed},
        {"prepare_seconds", result.prepare_seconds},
        {"repeats", options.repeats},
        {"seconds", best_seconds},
        {"lammps_seconds", result.lammps_binary ? nlohmann::json(best_lammps_seconds) : nullptr},
        {"seconds_each", result.seconds},
        {"lammps_seconds_each", result.lammps_seconds},
        {"cpu_particle_steps_per_second", ours_cpu},
        {"lammps_cpu_particle_steps_per_second", nullable(theirs_cpu)},
        {"cpu_ratio", nullable(ratio_cpu)},
        {"cpu_seconds_each", result.cpu_seconds},
        {"lammps_cpu_seconds_each", result.lammps_cpu_seconds},
        {"lammps_version",
         result.lammps_binary ? nlohmann::json(result.lammps_version) : nlohmann::json(nullptr)},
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
      "standard system: %zu particles (%zu bulk, %zu bottom wall, %zu top wall), "
      "dt %g, skin %g, sample interval %g\n",
      result.particles, result.bulk, result.bottom_wall, result.top_wall, spec.dt,
      NeighborList::kDefaultSkin, spec.sample_interval);
  std::printf("prepared in %.2f s; timed %llu steps after %llu warm-up steps, fastest of %llu\n",
              result.prepare_seconds, static_cast<unsigned long long>(options.steps),
              static_cast<unsigned long long>(options.warmup),
              static_cast<unsigned long long>(options.repeats));
  std::printf("particle-steps/s counts all particles (bulk + walls) in both engines\n");
  std::printf("shearflow: %10.4g particle-steps/s (%.3f s)\n", ours, best_seconds);
  if (result.lammps_binary) {
    std::printf("LAMMPS:    %10.4g particle-steps/s (%.3f s loop time, LAMMPS %s, 1 thread)\n",
                *theirs, best_lammps_seconds, result.lammps_version.c_str());
    std::printf("ratio:     %.2f\n", *ratio);
    if (ratio_cpu) {
      std::printf("by CPU time: shearflow %.4g, LAMMPS %.4g particle-steps/s, ratio %.2f\n",
                  ours_cpu, *theirs_cpu, *ratio_cpu);
    }
  } else {
    std::printf("LAMMPS:    missing (no lmp on the PATH; install the Debian package lammps)\n");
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
    std::printf("trajectory check skipped: LAMMPS is missing\n");
  }
  if (!options.workdir.empty()) {
    std::printf("LAMMPS files kept in %s\n", workdir.path().c_str());
  }
  return 0;
}

}  // namespace shearflow::cli
