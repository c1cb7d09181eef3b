#include "checkpoint.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "checkpoint_io.hpp"
#include "spec_fields.hpp"

namespace shearflow {
namespace {

constexpr char kMagic[8] = {'S', 'H', 'F', 'L', 'C', 'K', 'P', 'T'};
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8;
constexpr std::size_t kTrailerBytes = 8;

}  // namespace

// The spec's fields in the order of spec_fields(), those the format carries for this
// spec (in_checkpoint): doubles, integers, a word as its position in the field's list
// (one byte), a list as its length and doubles, as checkpoint_format_version(spec) has them.
std::uint32_t checkpoint_format_version(const ExperimentSpec& spec) {
  if (spec.geometry == Geometry::Couette) return kCouetteCheckpointFormatVersion;
  if (!spec.observes_at_default()) return kObservationIntervalCheckpointFormatVersion;
  if (spec.end_at == RunEnd::Decided) return kDecidedEndCheckpointFormatVersion;
  return kCheckpointFormatVersion;
}

void put_spec(ByteWriter& out, const ExperimentSpec& spec) {
  const std::uint32_t version = checkpoint_format_version(spec);
  for (const SpecField& field : spec_fields()) {
    if (!in_checkpoint(field, spec, version)) continue;
    switch (field.kind) {
      case FieldKind::Number:
        out.put(spec.*field.number);
        break;
      case FieldKind::Integer:
        out.put(spec.*field.integer);
        break;
      case FieldKind::Word: {
        const auto position = std::find(field.words.begin(), field.words.end(), field.word(spec)) -
                              field.words.begin();
        out.put(static_cast<std::uint8_t>(position));
        break;
      }
      case FieldKind::NumberList:
        out.put_vector(spec.*field.numbers);
        break;
    }
  }
}

// Fields a version does not carry keep their defaults (b_t = bulk_temperature = 0 before
// version 3, the planar geometry before version 4).
ExperimentSpec get_spec(ByteReader& in, std::uint32_t version) {
  ExperimentSpec spec;
  for (const SpecField& field : spec_fields()) {
    if (!in_checkpoint(field, spec, version)) continue;
    switch (field.kind) {
      case FieldKind::Number:
        spec.*field.number = in.get<double>();
        break;
      case FieldKind::Integer:
        spec.*field.integer = in.get<std::uint64_t>();
        break;
      case FieldKind::Word: {
        const auto position = in.get<std::uint8_t>();
        if (position >= field.words.size()) {
          throw std::invalid_argument(std::string("checkpoint: bad ") + field.key + " code");
        }
        field.set_word(spec, field.words[position]);
        break;
      }
      case FieldKind::NumberList:
        spec.*field.numbers = in.get_vector<double>();
        break;
    }
  }
  // Version 4 is the Couette cell's only, version 5 a planar run's that ends once decided,
  // version 6 a planar run's that observes at another interval than the default.
  const bool couette = spec.geometry == Geometry::Couette;
  if ((version == kCouetteCheckpointFormatVersion) != couette ||
      (version == kDecidedEndCheckpointFormatVersion && spec.end_at != RunEnd::Decided) ||
      (version == kObservationIntervalCheckpointFormatVersion) == spec.observes_at_default()) {
    throw std::invalid_argument(
        "checkpoint: bad geometry, end_at or observation_interval for format version " +
        std::to_string(version));
  }
  try {
    spec.validate();
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(std::string("checkpoint: stored ") + error.what());
  }
  return spec;
}

namespace {

// Version 5: the RunEndState after samples_done.
void put_run_end(ByteWriter& out, const RunEndState& state) {
  out.put(static_cast<std::uint8_t>(state.decision));
  out.put(state.window_time);
  out.put(state.window_min);
  out.put(state.window_max);
}

RunEndState get_run_end(ByteReader& in) {
  RunEndState state;
  const auto decision = in.get<std::uint8_t>();
  if (decision > static_cast<std::uint8_t>(RunDecision::Stopped)) {
    throw std::invalid_argument("checkpoint: bad run-end decision code " +
                                std::to_string(decision));
  }
  state.decision = static_cast<RunDecision>(decision);
  state.window_time = in.get<double>();
  state.window_min = in.get<double>();
  state.window_max = in.get<double>();
  return state;
}

}  // namespace

// Checks the envelope and returns the format version and the payload.
CheckpointPayload open_checkpoint(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kHeaderBytes + kTrailerBytes) {
    throw std::invalid_argument("checkpoint: truncated (" + std::to_string(bytes.size()) +
                                " bytes, shorter than the header)");
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw std::invalid_argument("checkpoint: not a shearflow checkpoint (bad magic)");
  }
  ByteReader header(bytes.subspan(8, kHeaderBytes - 8));
  const auto version = header.get<std::uint32_t>();
  header.get<std::uint32_t>();
  const auto payload_bytes = header.get<std::uint64_t>();
  if (version < kOldestCheckpointFormatVersion || version > kNewestCheckpointFormatVersion) {
    throw std::invalid_argument("checkpoint: format version " + std::to_string(version) +
                                " is not supported (this build reads versions " +
                                std::to_string(kOldestCheckpointFormatVersion) + " to " +
                                std::to_string(kNewestCheckpointFormatVersion) + ")");
  }
  if (payload_bytes != bytes.size() - kHeaderBytes - kTrailerBytes) {
    throw std::invalid_argument("checkpoint: truncated or padded (header says " +
                                std::to_string(payload_bytes) + " payload bytes, file has " +
                                std::to_string(bytes.size() - kHeaderBytes - kTrailerBytes) + ")");
  }
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - kTrailerBytes, sizeof stored);
  if (stored != fnv1a64(bytes.first(bytes.size() - kTrailerBytes))) {
    throw std::invalid_argument("checkpoint: checksum mismatch (file corrupted)");
  }
  return {version, bytes.subspan(kHeaderBytes, payload_bytes)};
}

std::vector<std::uint8_t> seal_checkpoint(std::uint32_t version,
                                          const std::vector<std::uint8_t>& payload) {
  ByteWriter file;
  for (char c : kMagic) file.put(c);
  file.put(version);
  file.put(std::uint32_t{0});
  file.put(static_cast<std::uint64_t>(payload.size()));
  auto& bytes = file.bytes();
  bytes.insert(bytes.end(), payload.begin(), payload.end());
  file.put(fnv1a64(bytes));
  return std::move(bytes);
}

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (std::uint8_t byte : bytes) {
    hash ^= byte;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

std::vector<std::uint8_t> encode_checkpoint(const SimulationState& state) {
  ByteWriter payload;
  put_spec(payload, state.spec);
  payload.put(state.step);
  payload.put(state.samples_done);
  const std::uint32_t version = checkpoint_format_version(state.spec);
  if (version >= kDecidedEndCheckpointFormatVersion) put_run_end(payload, state.run_end);
  payload.put(state.rng_state);
  payload.put(state.shear_modulus);
  const ParticleSystem& s = state.system;
  payload.put(s.box_x);
  payload.put(s.box_y);
  payload.put(s.y_low);
  payload.put(static_cast<std::uint8_t>(s.periodic_y));
  for (const auto* array : {&s.x, &s.y, &s.vx, &s.vy, &s.fx, &s.fy, &s.diameter}) {
    payload.put_vector(*array);
  }
  payload.put_vector(s.role);
  payload.put(state.walls.top_displacement);
  payload.put(state.walls.top_velocity);
  payload.put_vector(state.walls.rest_y);
  payload.put_vector(state.x_ref);
  payload.put_vector(state.y_ref);
  const SampleSums& sums = state.sums;
  payload.put(sums.observations);
  for (const auto* array : {&sums.count, &sums.sum_vx, &sums.sum_vy, &sums.sum_vy2, &sums.area}) {
    payload.put_vector(*array);
  }
  for (double value :
       {sums.stress_kinetic, sums.stress_conservative, sums.stress_damping, sums.wall_top,
        sums.wall_bottom, sums.kinetic_energy, sums.potential_energy, sums.contacts}) {
    payload.put(value);
  }
  for (const auto* array : {&sums.phase_count, &sums.phase_sum_theta, &sums.phase_sum_theta2,
                            &sums.phase_sum_vy, &sums.phase_sum_vy2, &sums.phase_sum_theta_vy}) {
    payload.put_vector(*array);
  }
  payload.put_vector(s.omega);  // version 3
  payload.put_vector(s.torque);
  if (state.spec.protocol == Protocol::Glass) {
    const GlassState& glass = state.glass;
    payload.put(glass.k_0);
    for (const auto* array :
         {&glass.unwrapped_x, &glass.unwrapped_y, &glass.last_x, &glass.last_y}) {
      payload.put_vector(*array);
    }
    payload.put_vector(glass.origin_steps);
    for (std::size_t o = 0; o < glass.origin_steps.size(); ++o) {
      payload.put_vector(glass.origin_x[o]);
      payload.put_vector(glass.origin_y[o]);
    }
  }

  return seal_checkpoint(version, payload.bytes());
}

SimulationState decode_checkpoint(std::span<const std::uint8_t> bytes) {
  const CheckpointPayload payload = open_checkpoint(bytes);
  if (payload.version == kCouetteCheckpointFormatVersion) {
    throw std::invalid_argument(
        "checkpoint: a Couette cell's checkpoint (format version 4), not a planar one");
  }
  ByteReader in(payload.bytes);
  SimulationState state;
  state.spec = get_spec(in, payload.version);
  state.step = in.get<std::uint64_t>();
  state.samples_done = in.get<std::uint64_t>();
  if (payload.version >= kDecidedEndCheckpointFormatVersion) state.run_end = get_run_end(in);
  state.rng_state = in.get<std::array<std::uint64_t, 4>>();
  state.shear_modulus = in.get<double>();
  ParticleSystem& s = state.system;
  s.box_x = in.get<double>();
  s.box_y = in.get<double>();
  s.y_low = in.get<double>();
  s.periodic_y = in.get<std::uint8_t>() != 0;
  for (auto* array : {&s.x, &s.y, &s.vx, &s.vy, &s.fx, &s.fy, &s.diameter}) {
    *array = in.get_vector<double>();
  }
  s.role = in.get_vector<ParticleRole>();
  state.walls.top_displacement = in.get<double>();
  state.walls.top_velocity = in.get<double>();
  state.walls.rest_y = in.get_vector<double>();
  state.x_ref = in.get_vector<double>();
  state.y_ref = in.get_vector<double>();
  SampleSums& sums = state.sums;
  sums.observations = in.get<std::uint64_t>();
  for (auto* array : {&sums.count, &sums.sum_vx, &sums.sum_vy, &sums.sum_vy2, &sums.area}) {
    *array = in.get_vector<double>();
  }
  for (double* value :
       {&sums.stress_kinetic, &sums.stress_conservative, &sums.stress_damping, &sums.wall_top,
        &sums.wall_bottom, &sums.kinetic_energy, &sums.potential_energy, &sums.contacts}) {
    *value = in.get<double>();
  }
  const int phase_bins = vibration_phase_bins(state.spec);
  std::vector<double>* const phase_sums[] = {&sums.phase_count,      &sums.phase_sum_theta,
                                             &sums.phase_sum_theta2, &sums.phase_sum_vy,
                                             &sums.phase_sum_vy2,    &sums.phase_sum_theta_vy};
  if (payload.version >= 2) {
    for (auto* array : phase_sums) *array = in.get_vector<double>();
  } else {
    const std::size_t slots = sums.count.size() * static_cast<std::size_t>(phase_bins);
    for (auto* array : phase_sums) array->assign(slots, 0.0);
    if (phase_bins == 1) {  // one phase bin, theta = 0: the per-bin sums themselves
      sums.phase_count = sums.count;
      sums.phase_sum_vy = sums.sum_vy;
      sums.phase_sum_vy2 = sums.sum_vy2;
    }
  }
  if (payload.version >= 3) {
    s.omega = in.get_vector<double>();
    s.torque = in.get_vector<double>();
  } else {  // written before dynamic friction: b_t = 0, nothing rotates
    s.omega.assign(s.x.size(), 0.0);
    s.torque.assign(s.x.size(), 0.0);
  }
  GlassState& glass = state.glass;
  if (state.spec.protocol == Protocol::Glass) {
    glass.k_0 = in.get<double>();
    for (auto* array : {&glass.unwrapped_x, &glass.unwrapped_y, &glass.last_x, &glass.last_y}) {
      *array = in.get_vector<double>();
    }
    glass.origin_steps = in.get_vector<std::uint64_t>();
    if (glass.origin_steps.size() > static_cast<std::size_t>(kSelfOrigins)) {
      throw std::invalid_argument("checkpoint: " + std::to_string(glass.origin_steps.size()) +
                                  " glass time origins, more than " + std::to_string(kSelfOrigins));
    }
    for (std::size_t o = 0; o < glass.origin_steps.size(); ++o) {
      glass.origin_x.push_back(in.get_vector<double>());
      glass.origin_y.push_back(in.get_vector<double>());
    }
  }
  if (!in.at_end()) throw std::invalid_argument("checkpoint: trailing bytes after the state");

  const std::size_t n = s.x.size();
  const int bins = state.spec.bin_count();
  bool consistent = n > 0 && s.y.size() == n && s.vx.size() == n && s.vy.size() == n &&
                    s.fx.size() == n && s.fy.size() == n && s.diameter.size() == n &&
                    s.role.size() == n && s.omega.size() == n && s.torque.size() == n &&
                    state.x_ref.size() == n && state.y_ref.size() == n &&
                    state.walls.rest_y.size() == n - s.count(ParticleRole::Bulk) &&
                    sums.count.size() == static_cast<std::size_t>(bins);
  for (const auto* array : {&sums.sum_vx, &sums.sum_vy, &sums.sum_vy2, &sums.area}) {
    consistent = consistent && array->size() == sums.count.size();
  }
  for (const auto* array : phase_sums) {
    consistent = consistent && array->size() == static_cast<std::size_t>(bins) *
                                                    static_cast<std::size_t>(phase_bins);
  }
  for (auto role : s.role) consistent = consistent && static_cast<int>(role) <= 2;
  if (state.spec.protocol == Protocol::Glass) {
    for (const auto* array :
         {&glass.unwrapped_x, &glass.unwrapped_y, &glass.last_x, &glass.last_y}) {
      consistent = consistent && array->size() == n;
    }
    for (std::size_t o = 0; o < glass.origin_steps.size(); ++o) {
      consistent = consistent && glass.origin_x[o].size() == n && glass.origin_y[o].size() == n;
    }
  }
  if (!consistent) throw std::invalid_argument("checkpoint: inconsistent array sizes");
  return state;
}

CheckpointInfo inspect_checkpoint(std::span<const std::uint8_t> bytes) {
  const CheckpointPayload payload = open_checkpoint(bytes);
  ByteReader in(payload.bytes);
  CheckpointInfo info;
  info.format_version = payload.version;
  info.spec = get_spec(in, payload.version);
  info.step = in.get<std::uint64_t>();
  info.samples_done = in.get<std::uint64_t>();
  if (payload.version >= kDecidedEndCheckpointFormatVersion) {
    info.decision = get_run_end(in).decision;
  }
  info.time = static_cast<double>(info.step) * info.spec.dt;
  return info;
}

}  // namespace shearflow
