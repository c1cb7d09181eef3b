#include "couette_checkpoint.hpp"

#include "checkpoint.hpp"
#include "checkpoint_io.hpp"

namespace shearflow {

std::vector<std::uint8_t> encode_couette_checkpoint(const CouetteState& state) {
  ByteWriter payload;
  put_spec(payload, state.spec);
  payload.put(state.step);
  payload.put(state.samples_done);
  payload.put(state.rng_state);
  const ParticleSystem& s = state.system;
  payload.put(s.box_x);
  payload.put(s.box_y);
  payload.put(s.y_low);
  for (const auto* array : {&s.x, &s.y, &s.vx, &s.vy, &s.fx, &s.fy, &s.diameter}) {
    payload.put_vector(*array);
  }
  payload.put_vector(s.role);
  payload.put_vector(state.rings.rest_x);
  payload.put_vector(state.rings.rest_y);
  payload.put_vector(state.tracers);
  payload.put_vector(state.x_ref);
  payload.put_vector(state.y_ref);
  const CouetteSums& sums = state.sums;
  payload.put(sums.observations);
  for (const auto* array :
       {&sums.count, &sums.sum_vtheta, &sums.sum_vtheta2, &sums.sum_vr, &sums.area}) {
    payload.put_vector(*array);
  }
  for (double value : {sums.torque_inner, sums.torque_outer, sums.kinetic_energy,
                       sums.potential_energy, sums.contacts}) {
    payload.put(value);
  }
  if (state.spec.b_t > 0.0) {  // dynamic friction: the spins and the torques last
    payload.put_vector(s.omega);
    payload.put_vector(s.torque);
  }
  return seal_checkpoint(kCouetteCheckpointFormatVersion, payload.bytes());
}

CouetteState decode_couette_checkpoint(std::span<const std::uint8_t> bytes) {
  const CheckpointPayload payload = open_checkpoint(bytes);
  if (payload.version != kCouetteCheckpointFormatVersion) {
    throw std::invalid_argument("checkpoint: a planar cell's checkpoint (format version " +
                                std::to_string(payload.version) + "), not a Couette one");
  }
  ByteReader in(payload.bytes);
  CouetteState state;
  state.spec = get_spec(in, payload.version);
  state.step = in.get<std::uint64_t>();
  state.samples_done = in.get<std::uint64_t>();
  state.rng_state = in.get<std::array<std::uint64_t, 4>>();
  ParticleSystem& s = state.system;
  s.box_x = in.get<double>();
  s.box_y = in.get<double>();
  s.y_low = in.get<double>();
  s.periodic_y = false;
  for (auto* array : {&s.x, &s.y, &s.vx, &s.vy, &s.fx, &s.fy, &s.diameter}) {
    *array = in.get_vector<double>();
  }
  s.role = in.get_vector<ParticleRole>();
  state.rings.rest_x = in.get_vector<double>();
  state.rings.rest_y = in.get_vector<double>();
  state.tracers = in.get_vector<std::int32_t>();
  state.x_ref = in.get_vector<double>();
  state.y_ref = in.get_vector<double>();
  CouetteSums& sums = state.sums;
  sums.observations = in.get<std::uint64_t>();
  for (auto* array : {&sums.count, &sums.sum_vtheta, &sums.sum_vtheta2, &sums.sum_vr, &sums.area}) {
    *array = in.get_vector<double>();
  }
  for (double* value : {&sums.torque_inner, &sums.torque_outer, &sums.kinetic_energy,
                        &sums.potential_energy, &sums.contacts}) {
    *value = in.get<double>();
  }
  if (state.spec.b_t > 0.0) {
    s.omega = in.get_vector<double>();
    s.torque = in.get_vector<double>();
  } else {  // without friction nothing spins (every file written before b_t was accepted)
    s.omega.assign(s.x.size(), 0.0);
    s.torque.assign(s.x.size(), 0.0);
  }
  if (!in.at_end()) throw std::invalid_argument("checkpoint: trailing bytes after the state");

  const std::size_t n = s.x.size();
  const std::size_t rings = n - s.count(ParticleRole::Bulk);
  const auto bins = static_cast<std::size_t>(state.spec.bin_count());
  bool consistent = n > 0 && s.y.size() == n && s.vx.size() == n && s.vy.size() == n &&
                    s.fx.size() == n && s.fy.size() == n && s.diameter.size() == n &&
                    s.role.size() == n && s.omega.size() == n && s.torque.size() == n &&
                    state.x_ref.size() == n && state.y_ref.size() == n &&
                    state.rings.rest_x.size() == rings && state.rings.rest_y.size() == rings;
  for (const auto* array :
       {&sums.count, &sums.sum_vtheta, &sums.sum_vtheta2, &sums.sum_vr, &sums.area}) {
    consistent = consistent && array->size() == bins;
  }
  for (auto role : s.role) {
    consistent = consistent && (role == ParticleRole::Bulk || role == ParticleRole::InnerRing ||
                                role == ParticleRole::OuterRing);
  }
  for (auto tracer : state.tracers) {
    consistent = consistent && tracer >= 0 && static_cast<std::size_t>(tracer) < n;
  }
  if (!consistent) throw std::invalid_argument("checkpoint: inconsistent array sizes");
  return state;
}

}  // namespace shearflow
