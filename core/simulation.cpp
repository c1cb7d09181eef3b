#include "simulation.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

#include "bulk_thermostat.hpp"
#include "checkpoint.hpp"
#include "couette_simulation.hpp"
#include "force_compute.hpp"
#include "glass_protocol.hpp"
#include "integrator.hpp"
#include "neighbor_list.hpp"
#include "observables.hpp"
#include "packing.hpp"
#include "rng.hpp"
#include "wall_drive.hpp"

namespace shearflow {
namespace {

// Names the first key in which two specs differ (for a mismatched checkpoint).
std::string first_difference(const ExperimentSpec& a, const ExperimentSpec& b) {
  auto number = [](double v) { return std::to_string(v); };
  const struct {
    const char* key;
    bool differs;
    std::string left, right;
  } fields[] = {
      {"phi", a.phi != b.phi, number(a.phi), number(b.phi)},
      {"u", a.u != b.u, number(a.u), number(b.u)},
      {"b_n", a.b_n != b.b_n, number(a.b_n), number(b.b_n)},
      {"seed", a.seed != b.seed, std::to_string(a.seed), std::to_string(b.seed)},
      {"omega", a.omega != b.omega, number(a.omega), number(b.omega)},
      {"vibrated_wall", a.vibrated_wall != b.vibrated_wall, to_string(a.vibrated_wall),
       to_string(b.vibrated_wall)},
      {"amplitude", a.amplitude != b.amplitude, number(a.amplitude), number(b.amplitude)},
      {"mode", a.mode != b.mode, to_string(a.mode), to_string(b.mode)},
      {"stress", a.stress != b.stress, number(a.stress), number(b.stress)},
      {"L_y", a.L_y != b.L_y, number(a.L_y), number(b.L_y)},
      {"aspect", a.aspect != b.aspect, number(a.aspect), number(b.aspect)},
      {"dt", a.dt != b.dt, number(a.dt), number(b.dt)},
      {"sample_interval", a.sample_interval != b.sample_interval, number(a.sample_interval),
       number(b.sample_interval)},
      {"bin_height", a.bin_height != b.bin_height, number(a.bin_height), number(b.bin_height)},
      {"protocol", a.protocol != b.protocol, to_string(a.protocol), to_string(b.protocol)},
      {"b_t", a.b_t != b.b_t, number(a.b_t), number(b.b_t)},
      {"bulk_temperature", a.bulk_temperature != b.bulk_temperature, number(a.bulk_temperature),
       number(b.bulk_temperature)},
      {"observation_interval", a.observation_interval != b.observation_interval,
       number(a.observation_interval), number(b.observation_interval)},
      {"temperatures", a.temperatures != b.temperatures,
       std::to_string(a.temperatures.size()) + " values",
       std::to_string(b.temperatures.size()) + " values"},
      {"temperature_interval", a.temperature_interval != b.temperature_interval,
       number(a.temperature_interval), number(b.temperature_interval)},
      {"equilibration_time", a.equilibration_time != b.equilibration_time,
       number(a.equilibration_time), number(b.equilibration_time)},
  };
  for (const auto& field : fields) {
    if (field.differs) {
      return std::string("'") + field.key + "' is " + field.left + " in the checkpoint, " +
             field.right + " in the spec";
    }
  }
  return "no difference";
}

// Protocol shear_wave: the quenched packing kept doubly periodic (all bulk), with
// random velocities of zero total momentum at temperature kShearWaveTemperature; G
// from the same packing with its walls cut (static_shear_modulus).
ParticleSystem prepare_quiescent_packing(const ExperimentSpec& spec, Rng& rng,
                                         double& shear_modulus) {
  ParticleSystem system = quench_periodic_packing(spec, rng).system;
  ParticleSystem walled = system;
  cut_walls(walled, spec.L_y);
  shear_modulus = static_shear_modulus(walled, spec.L_y);
  set_velocities(system, kShearWaveTemperature, rng);
  return system;
}

}  // namespace

struct Simulation::Impl {
  SimulationState state;
  NeighborList list;
  ForceCompute forces;
  WallDrive walls;
  SampleAccumulator accumulator;
  VelocityVerlet integrator;
  std::uint64_t stride;
  bool rotating;  // dynamic friction: the disks' angular velocities are integrated
  BulkThermostat thermostat;
  bool thermostatted;  // bulk_temperature > 0
  // The thermostats' noise (bulk_temperature > 0, or protocol glass); its state is the
  // checkpoint's rng_state.
  Rng rng;
  // Protocol glass: the observer.
  std::optional<GlassObserver> glass;

  explicit Impl(SimulationState initial)
      : state(std::move(initial)),
        list(NeighborList::skin_for(state.spec.dt)),
        forces(state.spec.protocol == Protocol::Shear ? state.spec.b_n : 0.0, state.spec.b_t),
        walls(state.spec, state.system),
        accumulator(state.spec, walls.bulk_count()),
        integrator(state.spec.dt),
        stride(state.spec.steps_per_observation()),
        rotating(state.spec.b_t > 0.0),
        thermostat(state.spec, walls.bulk_count()),
        thermostatted(state.spec.bulk_temperature > 0.0) {
    rng.set_state(state.rng_state);
    if (state.spec.protocol == Protocol::Glass) {
      glass.emplace(state.spec, state.system, state.glass);
    }
  }

  // One step: the integrator's kick and drift, the walls' motion, the forces at the
  // new positions (damping sees half-step bulk velocities), the final kick, and the
  // observables.
  void step(const SampleSink& sink) {
    ParticleSystem& s = state.system;
    const std::size_t bulk = walls.bulk_count();
    integrator.first_half(s, bulk);
    if (rotating) integrator.rotation_half(s, bulk);
    const std::uint64_t next = state.step + 1;
    const double t_new = static_cast<double>(next) * state.spec.dt;
    walls.move(s, state.walls, t_new);
    list.update(s);
    const bool observe = next % stride == 0;
    PairObservables pairs;
    if (observe) {
      pairs = forces.compute_observed(s, list);
    } else {
      forces.compute(s, list);
    }
    if (thermostatted) thermostat.apply(s, rng);
    integrator.second_half(s, bulk);
    if (rotating) integrator.rotation_half(s, bulk);
    if (glass) langevin_kick(s, glass->schedule().temperature(state.step), state.spec.dt, rng);
    walls.finish_step(s, state.walls);
    state.step = next;
    if (observe) {
      accumulator.add(state.sums, s, pairs, walls.top_force(s), walls.bottom_force(s), t_new);
    }
    if (next % state.spec.steps_per_sample() == 0) {
      Sample sample = accumulator.finish(state.sums, state.samples_done, next, t_new,
                                         state.walls.top_displacement);
      if (state.spec.protocol == Protocol::ShearWave) {
        sample.transverse_current = transverse_current(s, kShearWaveModes);
        sample.shear_modulus = state.shear_modulus;
      }
      if (glass) sample.glass = glass->observe(state.glass, s, next, state.spec.steps_per_sample());
      if (state.spec.end_at == RunEnd::Decided) update_run_end(state.run_end, t_new, sample.strain);
      ++state.samples_done;
      if (sink) sink(sample);
    }
  }
};

Simulation::Simulation(const ExperimentSpec& spec) {
  spec.validate();
  if (spec.geometry == Geometry::Couette) {
    couette_ = std::make_unique<CouetteSimulation>(spec);
    return;
  }
  Rng rng(spec.seed);
  SimulationState initial;
  initial.spec = spec;
  if (spec.protocol == Protocol::Shear) {
    initial.system = prepare_packing(spec, rng).system;
  } else if (spec.protocol == Protocol::ShearWave) {
    initial.system = prepare_quiescent_packing(spec, rng, initial.shear_modulus);
  } else {
    initial.system = quench_periodic_packing(spec, rng).system;
    set_velocities(initial.system, spec.temperatures.front(), rng);
  }
  initial.rng_state = rng.state();
  impl_ = std::make_unique<Impl>(std::move(initial));
  Impl& impl = *impl_;
  if (impl.glass) impl.state.glass = impl.glass->initial_state(impl.state.system);
  impl.state.walls = impl.walls.initial_state(impl.state.system);
  impl.state.sums.reset(spec.bin_count(), vibration_phase_bins(spec));
  impl.list.build(impl.state.system);
  impl.forces.compute(impl.state.system, impl.list);
}

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::Simulation(std::unique_ptr<CouetteSimulation> couette) : couette_(std::move(couette)) {}

Simulation Simulation::resume(const ExperimentSpec& spec,
                              std::span<const std::uint8_t> checkpoint) {
  spec.validate();
  if (spec.geometry == Geometry::Couette) {
    return Simulation(
        std::make_unique<CouetteSimulation>(CouetteSimulation::resume(spec, checkpoint)));
  }
  SimulationState state = decode_checkpoint(checkpoint);
  if (!same_trajectory(state.spec, spec)) {
    throw std::invalid_argument("checkpoint: written for another spec: " +
                                first_difference(state.spec, spec));
  }
  if (state.step > spec.total_steps()) {
    throw std::invalid_argument("checkpoint: at step " + std::to_string(state.step) +
                                ", beyond t_end = " + std::to_string(spec.t_end));
  }
  state.spec.t_end = spec.t_end;
  auto x_ref = std::move(state.x_ref);
  auto y_ref = std::move(state.y_ref);
  auto impl = std::make_unique<Impl>(std::move(state));
  impl->list.build_from_reference(impl->state.system, std::move(x_ref), std::move(y_ref));
  return Simulation(std::move(impl));
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

std::uint64_t Simulation::advance(std::uint64_t max_steps, const SampleSink& sink) {
  if (couette_) return couette_->advance(max_steps, sink);
  const std::uint64_t end = impl_->state.spec.total_steps();
  std::uint64_t taken = 0;
  while (taken < max_steps && impl_->state.step < end &&
         impl_->state.run_end.decision == RunDecision::Open) {
    impl_->step(sink);
    ++taken;
  }
  return taken;
}

bool Simulation::finished() const {
  if (couette_) return couette_->finished();
  return impl_->state.step >= total_steps() || decision() != RunDecision::Open;
}
RunDecision Simulation::decision() const {
  return couette_ ? RunDecision::Open : impl_->state.run_end.decision;
}
std::uint64_t Simulation::step() const {
  if (couette_) return couette_->step();
  return impl_->state.step;
}
double Simulation::time() const {
  if (couette_) return couette_->time();
  return static_cast<double>(impl_->state.step) * impl_->state.spec.dt;
}
double Simulation::rotations() const {
  return couette_ ? couette_->rotations() : 0.0;
}
std::uint64_t Simulation::total_steps() const {
  if (couette_) return couette_->total_steps();
  return impl_->state.spec.total_steps();
}
std::uint64_t Simulation::samples_done() const {
  if (couette_) return couette_->samples_done();
  return impl_->state.samples_done;
}
const ExperimentSpec& Simulation::spec() const {
  if (couette_) return couette_->spec();
  return impl_->state.spec;
}
const ParticleSystem& Simulation::system() const {
  if (couette_) return couette_->system();
  return impl_->state.system;
}

std::uint64_t Simulation::neighbor_builds() const {
  if (couette_) return couette_->neighbor_builds();
  return impl_->list.builds();
}

std::vector<std::uint8_t> Simulation::checkpoint() const {
  if (couette_) return couette_->checkpoint();
  SimulationState copy = impl_->state;
  copy.rng_state = impl_->rng.state();
  copy.x_ref = impl_->list.x_reference();
  copy.y_ref = impl_->list.y_reference();
  return encode_checkpoint(copy);
}

}  // namespace shearflow
