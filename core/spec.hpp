#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace shearflow {

enum class VibratedWall { None, Top, Bottom };
enum class DriveMode { Velocity, Stress };
// shear: the paper's planar shear cell. shear_wave: the same prepared packing kept
// doubly periodic, undamped, from small random velocities, sampling the transverse
// current j_perp(k, t) for the shear-wave speed u_s (and the static shear modulus).
// glass: the same doubly periodic packing, undamped, under a Langevin thermostat
// walked down `temperatures` (core/glass_protocol.hpp), sampling S(k) and C(k_0, t).
enum class Protocol { Shear, ShearWave, Glass };
// planar: the paper's planar shear cell (walls at y = 0 and L_y, periodic in x).
// couette: the paper's 2D Couette cell (Figs. 13, 14): a rough inner ring of radius R_1
// rotating at Omega inside a still rough outer ring of radius R_2.
enum class Geometry { Planar, Couette };
// t_end: the run goes to t_end. decided (mode stress only): it ends as soon as its yield
// outcome is decided (core/run_end.hpp), at the latest at t_end.
enum class RunEnd { TEnd, Decided };

std::string to_string(VibratedWall wall);
std::string to_string(DriveMode mode);
VibratedWall parse_vibrated_wall(const std::string& text);  // throws std::invalid_argument
DriveMode parse_drive_mode(const std::string& text);        // throws std::invalid_argument
std::string to_string(Protocol protocol);
Protocol parse_protocol(const std::string& text);  // throws std::invalid_argument
std::string to_string(Geometry geometry);
Geometry parse_geometry(const std::string& text);  // throws std::invalid_argument
std::string to_string(RunEnd end);
RunEnd parse_run_end(const std::string& text);  // throws std::invalid_argument

// One experiment: a parameter point of the paper's planar-shear model plus a seed.
// Plain value type; validate() throws std::invalid_argument naming the key and value.
// Planar: the time between the observations a sample averages, unless a spec sets it
// (ExperimentSpec::observation_interval).
inline constexpr double kDefaultObservationInterval = 0.2;
// The largest time step a spec may ask for: a small-small collision (t_c = pi / omega_d =
// 2.22, the stiffest pair) still spans 22 steps. Which dt a sweep uses is the timestep
// study's choice (README, "The time step"), not this bound's.
inline constexpr double kMaxDt = 0.1;

struct ExperimentSpec {
  double phi = 0.0;        // packing fraction (required)
  double u = 0.0;          // top-wall velocity in velocity mode
  double b_n = 0.0375;     // normal damping coefficient (e = 0.92 small-small)
  std::uint64_t seed = 0;  // random initial positions (required)
  double omega = 0.0;      // vibration angular frequency
  VibratedWall vibrated_wall = VibratedWall::None;
  double amplitude = 0.2;  // vibration amplitude A
  DriveMode mode = DriveMode::Velocity;
  double stress = 0.0;            // applied shear stress F/L_x in stress mode
  double L_y = 72.7;              // distance between the walls
  double aspect = 0.25;           // L_x / L_y
  double dt = 0.01;               // time step: about t_collision / 220 for small-small pairs
  double t_end = 0.0;             // simulated time to reach (required; not part of identity)
  double sample_interval = 10.0;  // time between samples
  double bin_height = 2.8;        // target bin height, about 2 large diameters
  Protocol protocol = Protocol::Shear;
  // Dynamic friction: tangential damping coefficient of every contact (contact_law.hpp,
  // TangentialDampedContact); 0: frictionless disks, the paper's model.
  double b_t = 0.0;
  // Temperature <dv_y^2> at which a profile-unbiased Langevin thermostat holds the bulk
  // (bulk_thermostat.hpp); 0: no thermostat, the paper's athermal system.
  double bulk_temperature = 0.0;
  // Protocol glass only (empty / 0 otherwise): thermostat temperatures T (per degree of
  // freedom, unit mass: T = <dv_y^2>), strictly decreasing, each held for
  // temperature_interval; the first equilibration_time of each is not measured. Past
  // the last interval the last temperature holds.
  std::vector<double> temperatures;
  double temperature_interval = 0.0;
  double equilibration_time = 0.0;
  // Geometry couette only (0 for planar); bin_height is then the radial bin width.
  Geometry geometry = Geometry::Planar;
  double R_1 = 0.0;    // radius of the inner boundary (the inner ring is r < R_1)
  double R_2 = 0.0;    // radius of the outer boundary (the outer ring is r > R_2)
  double Omega = 0.0;  // the inner ring's angular velocity, counter-clockwise positive
  // When the run ends (planar, mode stress): at t_end, or once its yield outcome is
  // decided. Like t_end it says how long to run, not what is run: the aggregates pool
  // both (parameter_point leaves it out), but a job's id and its checkpoints carry it.
  RunEnd end_at = RunEnd::TEnd;
  // Planar: the time between the observations that each sample averages (its profiles,
  // stresses, energies), rounded to whole steps (at least one) and down to a divisor of
  // the sample's steps. How often the run is looked at, not what is run: the trajectory
  // is the same at any value. 0.2, ten observations per small-small collision time,
  // unless a spec says otherwise; the paper's sweeps observe every 1.0 (README, "The
  // time step and what a sweep costs": the spread this adds to a sample is under 1 % of
  // the spread between seeds).
  double observation_interval = kDefaultObservationInterval;
  bool observes_at_default() const { return observation_interval == kDefaultObservationInterval; }

  void validate() const;

  double L_x() const { return aspect * L_y; }
  std::uint64_t total_steps() const;            // steps to reach t_end
  std::uint64_t steps_per_sample() const;       // steps in one sample interval
  std::uint64_t steps_per_observation() const;  // steps between observations (planar)
  int bin_count() const;  // bins of height about bin_height across L_y (R_2 - R_1 for couette)
};

// True when a checkpoint of `a` can continue as `b`: every field but t_end equal.
bool same_trajectory(const ExperimentSpec& a, const ExperimentSpec& b);

// Wall slab thickness taken from the doubly periodic packing: two large diameters.
inline constexpr double kWallThickness = 2.8;
inline constexpr double kSmallDiameter = 1.0;
inline constexpr double kLargeDiameter = 1.4;
// Shear-wave protocol: initial kinetic temperature (per degree of freedom), far in the
// linear regime, and the number of wave numbers k_n = 2 pi n / L_x sampled (n = 1..3).
inline constexpr double kShearWaveTemperature = 1e-6;
inline constexpr int kShearWaveModes = 3;
// Couette rings: the inner ring is the annulus R_1 - kWallThickness < r < R_1, the outer
// ring R_2 < r < R_2 + kWallThickness, as thick as the planar walls; so R_1 must be at
// least kWallThickness (a thinner inner ring is no longer two large diameters deep).
// The gap R_2 - R_1 must hold at least kCouetteMinGap (four large diameters).
inline constexpr double kCouetteMinGap = 4.0 * kLargeDiameter;
// R_1 and R_2 when a Couette spec leaves them out (the paper does not give them): a gap
// of 15 small diameters, twice the paper's widest band (8), so the band and a still region
// outside it both fit, with about 1200 disks, the planar cell's 1100, so that the 80
// rotations of Fig. 14 cost what a planar run does; the ring speed Omega R_1 is then 0.05
// at the paper's Omega = 0.01, inside the planar runs' range of u.
inline constexpr double kCouetteDefaultR1 = 5.0;
inline constexpr double kCouetteDefaultR2 = 20.0;

}  // namespace shearflow
