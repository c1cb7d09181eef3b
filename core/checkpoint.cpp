#include "checkpoint.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "spec_fields.hpp"

namespace shearflow {
namespace {

constexpr char kMagic[8] = {'S', 'H', 'F', 'L', 'C', 'K', 'P', 'T'};
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8;
constexpr std::size_t kTrailerBytes = 8;

class ByteWriter {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* raw = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), raw, raw + sizeof(T));
  }
  template <typename T>
  void put_vector(const std::vector<T>& values) {
    put<std::uint64_t>(values.size());
    const auto* raw = reinterpret_cast<const std::uint8_t*>(values.data());
    bytes_.insert(bytes_.end(), raw, raw + values.size() * sizeof(T));
  }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  template <typename T>
  T get() {
    require(sizeof(T));
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  template <typename T>
  std::vector<T> get_vector() {
    const auto count = get<std::uint64_t>();
    if (count > (bytes_.size() - offset_) / sizeof(T)) {
      throw std::invalid_argument("checkpoint: array of " + std::to_string(count) +
                                  " elements at byte " + std::to_string(offset_) +
                                  " runs past the end of the file");
    }
    std::vector<T> values(count);
    // An empty vector's data() may be null, and memcpy from or to null is undefined
    // even for zero bytes.
    if (count > 0) std::memcpy(values.data(), bytes_.data() + offset_, count * sizeof(T));
    offset_ += count * sizeof(T);
    return values;
  }
  bool at_end() const { return offset_ == bytes_.size(); }

 private:
  void require(std::size_t n) const {
    if (bytes_.size() - offset_ < n) {
      throw std::invalid_argument("checkpoint: truncated at byte " + std::to_string(offset_));
    }
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t offset_ = 0;
};

// The spec's fields in the order of spec_fields(): doubles, integers, and a word as its
// position in the field's list (one byte).
void put_spec(ByteWriter& out, const ExperimentSpec& spec) {
  for (const SpecField& field : spec_fields()) {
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
    }
  }
}

ExperimentSpec get_spec(ByteReader& in) {
  ExperimentSpec spec;
  for (const SpecField& field : spec_fields()) {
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
    }
  }
  try {
    spec.validate();
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(std::string("checkpoint: stored ") + error.what());
  }
  return spec;
}

struct Payload {
  std::uint32_t version = 0;
  std::span<const std::uint8_t> bytes;
};

// Checks the envelope and returns the format version and the payload.
Payload payload_of(std::span<const std::uint8_t> bytes) {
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
  if (version < kOldestCheckpointFormatVersion || version > kCheckpointFormatVersion) {
    throw std::invalid_argument("checkpoint: format version " + std::to_string(version) +
                                " is not supported (this build reads versions " +
                                std::to_string(kOldestCheckpointFormatVersion) + " to " +
                                std::to_string(kCheckpointFormatVersion) + ")");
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

}  // namespace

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

  ByteWriter file;
  for (char c : kMagic) file.put(c);
  file.put(kCheckpointFormatVersion);
  file.put(std::uint32_t{0});
  file.put(static_cast<std::uint64_t>(payload.bytes().size()));
  auto& bytes = file.bytes();
  bytes.insert(bytes.end(), payload.bytes().begin(), payload.bytes().end());
  file.put(fnv1a64(bytes));
  return std::move(bytes);
}

SimulationState decode_checkpoint(std::span<const std::uint8_t> bytes) {
  const Payload payload = payload_of(bytes);
  ByteReader in(payload.bytes);
  SimulationState state;
  state.spec = get_spec(in);
  state.step = in.get<std::uint64_t>();
  state.samples_done = in.get<std::uint64_t>();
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
  if (!in.at_end()) throw std::invalid_argument("checkpoint: trailing bytes after the state");

  const std::size_t n = s.x.size();
  const int bins = state.spec.bin_count();
  bool consistent = n > 0 && s.y.size() == n && s.vx.size() == n && s.vy.size() == n &&
                    s.fx.size() == n && s.fy.size() == n && s.diameter.size() == n &&
                    s.role.size() == n && state.x_ref.size() == n && state.y_ref.size() == n &&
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
  if (!consistent) throw std::invalid_argument("checkpoint: inconsistent array sizes");
  return state;
}

CheckpointInfo inspect_checkpoint(std::span<const std::uint8_t> bytes) {
  const Payload payload = payload_of(bytes);
  ByteReader in(payload.bytes);
  CheckpointInfo info;
  info.format_version = payload.version;
  info.spec = get_spec(in);
  info.step = in.get<std::uint64_t>();
  info.samples_done = in.get<std::uint64_t>();
  info.time = static_cast<double>(info.step) * info.spec.dt;
  return info;
}

}  // namespace shearflow
