#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "spec.hpp"

namespace shearflow {

// One job of a sweep: its validated spec, canonical forms and content-hash id. The id
// names the trajectory (t_end left out), so a later t_end extends the same job.
struct SweepJob {
  ExperimentSpec spec;
  std::string canonical;   // canonical_spec(spec)
  std::string trajectory;  // canonical_trajectory(spec)
  std::string id;          // job_id_for(trajectory)
};

// A submitted sweep, validated and expanded into its jobs (duplicates removed).
struct ExpandedSweep {
  std::string name;
  nlohmann::json request;  // normalised {"base", "grid", "seeds": [...]}
  std::string id;          // hash of name and request
  std::vector<SweepJob> jobs;
};

// Largest number of jobs one sweep may expand into (LimitExceededError beyond).
inline constexpr std::size_t kMaxJobsPerSweep = 100000;

// Parses {"name", "base": {spec}, "grid": {"key": [values]}, "seeds": N | [seeds]}:
// one job per grid point and seed (an empty grid is the base point alone; seeds N
// means 1..N; grid points that differ only in t_end are one job, at the largest t_end).
// "grid" may also be a list of such objects, a union of grids: their points one after
// the other (so that each group of points can have the t_end it needs). Seeds vary
// slowest, so every point gets its first seed early. Grid keys must be spec keys other
// than seed. Throws std::invalid_argument naming the field and the value.
ExpandedSweep expand_sweep(const nlohmann::json& request);

// How many jobs `request` asks for (grid points times seeds, before duplicates are
// removed), read without validating anything else; 0 when that cannot be told, so that
// expand_sweep() names the fault. For refusing oversized sweeps before expanding them.
std::size_t requested_job_count(const nlohmann::json& request);

// A job's id: the first 16 hex digits (64 bits) of SHA-256 of its canonical trajectory.
std::string job_id_for(const std::string& trajectory);

}  // namespace shearflow
