#include "couette_simulation.hpp"

#include <stdexcept>
#include <string>

#include "couette_checkpoint.hpp"
#include "couette_forces.hpp"
#include "couette_neighbor_list.hpp"
#include "couette_observables.hpp"
#include "couette_packing.hpp"
#include "integrator.hpp"
#include "ring_drive.hpp"
#include "rng.hpp"

namespace shearflow {
namespace {

// Observations every ~0.2 time units (a divisor of the sample interval), as the planar
// cell's: ten per collision time.
std::uint64_t observation_stride(const ExperimentSpec& spec) {
  const std::uint64_t per_sample = spec.steps_per_sample();
  std::uint64_t stride = std::max<std::uint64_t>(1, std::llround(0.2 / spec.dt));
  while (per_sample % stride != 0) --stride;
  return stride;
}

// Names the first key in which two Couette specs differ (for a mismatched checkpoint).
std::string first_difference(const ExperimentSpec& a, const ExperimentSpec& b) {
  const std::pair<const char*, std::pair<double, double>> fields[] = {
      {"phi", {a.phi, b.phi}},
      {"b_n", {a.b_n, b.b_n}},
      {"b_t", {a.b_t, b.b_t}},
      {"seed", {static_cast<double>(a.seed), static_cast<double>(b.seed)}},
      {"R_1", {a.R_1, b.R_1}},
      {"R_2", {a.R_2, b.R_2}},
      {"Omega", {a.Omega, b.Omega}},
      {"dt", {a.dt, b.dt}},
      {"sample_interval", {a.sample_interval, b.sample_interval}},
      {"bin_height", {a.bin_height, b.bin_height}}};
  if (a.geometry != b.geometry) {
    return "'geometry' is " + to_string(a.geometry) + " in the checkpoint, " +
           to_string(b.geometry) + " in the spec";
  }
  for (const auto& [key, values] : fields) {
    if (values.first != values.second || (key == std::string("seed") && a.seed != b.seed)) {
      return std::string("'") + key + "' is " + std::to_string(values.first) +
             " in the checkpoint, " + std::to_string(values.second) + " in the spec";
    }
  }
  return "no difference";
}

}  // namespace

struct CouetteSimulation::Impl {
  CouetteState state;
  CouetteNeighborList list;
  CouetteForces forces;
  RingDrive rings;
  CouetteAccumulator accumulator;
  VelocityVerlet integrator;
  std::uint64_t stride;
  bool rotating;  // dynamic friction: the bulk disks' angular velocities are integrated

  explicit Impl(CouetteState initial)
      : state(std::move(initial)),
        forces(state.spec.b_n, state.spec.b_t),
        rings(state.spec, state.system),
        accumulator(state.spec, rings.bulk_count()),
        integrator(state.spec.dt),
        stride(observation_stride(state.spec)),
        rotating(state.spec.b_t > 0.0) {}

  // One step: kick and drift of the bulk, the rings placed at the new time, the forces
  // there (damping sees half-step bulk velocities and the rings' rigid ones), the final
  // kick, and the observables. With dynamic friction the bulk's spins take a half kick
  // after each kick, as in the planar cell.
  void step(const SampleSink& sink) {
    ParticleSystem& s = state.system;
    const std::size_t bulk = rings.bulk_count();
    integrator.first_half(s, bulk);
    if (rotating) integrator.rotation_half(s, bulk);
    const std::uint64_t next = state.step + 1;
    const double t_new = static_cast<double>(next) * state.spec.dt;
    rings.move(s, state.rings, t_new);
    list.update(s);
    const CouettePairSums pairs = forces.compute(s, list);
    integrator.second_half(s, bulk);
    if (rotating) integrator.rotation_half(s, bulk);
    state.step = next;
    if (next % stride == 0) accumulator.add(state.sums, s, pairs);
    if (next % state.spec.steps_per_sample() == 0) {
      const Sample sample =
          accumulator.finish(state.sums, s, state.tracers, state.samples_done, next, t_new);
      ++state.samples_done;
      if (sink) sink(sample);
    }
  }
};

CouetteSimulation::CouetteSimulation(const ExperimentSpec& spec) {
  spec.validate();
  if (spec.geometry != Geometry::Couette) {
    throw std::invalid_argument("spec: 'geometry' = \"planar\" is not a Couette cell");
  }
  Rng rng(spec.seed);
  CouetteState initial;
  initial.spec = spec;
  CouettePacking packing = prepare_couette_packing(spec, rng);
  initial.system = std::move(packing.system);
  initial.tracers = std::move(packing.tracers);
  initial.rng_state = rng.state();
  impl_ = std::make_unique<Impl>(std::move(initial));
  Impl& impl = *impl_;
  impl.state.rings = impl.rings.initial_state(impl.state.system);
  impl.state.sums.reset(spec.bin_count());
  impl.list.build(impl.state.system);
  impl.forces.compute(impl.state.system, impl.list);
}

CouetteSimulation::CouetteSimulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

CouetteSimulation CouetteSimulation::resume(const ExperimentSpec& spec,
                                            std::span<const std::uint8_t> checkpoint) {
  spec.validate();
  CouetteState state = decode_couette_checkpoint(checkpoint);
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
  return CouetteSimulation(std::move(impl));
}

CouetteSimulation::~CouetteSimulation() = default;
CouetteSimulation::CouetteSimulation(CouetteSimulation&&) noexcept = default;
CouetteSimulation& CouetteSimulation::operator=(CouetteSimulation&&) noexcept = default;

std::uint64_t CouetteSimulation::advance(std::uint64_t max_steps, const SampleSink& sink) {
  const std::uint64_t end = impl_->state.spec.total_steps();
  std::uint64_t taken = 0;
  while (taken < max_steps && impl_->state.step < end) {
    impl_->step(sink);
    ++taken;
  }
  return taken;
}

bool CouetteSimulation::finished() const {
  return impl_->state.step >= total_steps();
}
std::uint64_t CouetteSimulation::step() const {
  return impl_->state.step;
}
double CouetteSimulation::time() const {
  return static_cast<double>(impl_->state.step) * impl_->state.spec.dt;
}
double CouetteSimulation::rotations() const {
  return couette_rotations(impl_->state.spec, time());
}
std::uint64_t CouetteSimulation::total_steps() const {
  return impl_->state.spec.total_steps();
}
std::uint64_t CouetteSimulation::samples_done() const {
  return impl_->state.samples_done;
}
const ExperimentSpec& CouetteSimulation::spec() const {
  return impl_->state.spec;
}
const ParticleSystem& CouetteSimulation::system() const {
  return impl_->state.system;
}
std::uint64_t CouetteSimulation::neighbor_builds() const {
  return impl_->list.builds();
}
const std::vector<std::int32_t>& CouetteSimulation::tracers() const {
  return impl_->state.tracers;
}

std::vector<std::uint8_t> CouetteSimulation::checkpoint() const {
  CouetteState copy = impl_->state;
  copy.x_ref = impl_->list.x_reference();
  copy.y_ref = impl_->list.y_reference();
  return encode_couette_checkpoint(copy);
}

}  // namespace shearflow
