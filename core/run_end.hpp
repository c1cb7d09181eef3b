#pragma once

#include <cstdint>
#include <string>

// When a stress-controlled yield run has seen enough (spec end_at = decided): the rule
// the engine applies after every sample, and the state a checkpoint carries for it.
// Paper, Methods: sigma_0 is "the minimum shear stress above which the shear strain
// continues to increase beyond gamma = 10". A run that has gone on past the threshold by
// another threshold flows; one whose strain has not moved for a long window, below the
// threshold, has stopped; any other goes on, to t_end at the latest.
namespace shearflow {

// The paper's flow threshold on |strain| (analysis::YieldCriterion uses the same).
inline constexpr double kYieldStrain = 10.0;

struct RunEndRule {
  // Flows once |strain| reaches flow_strain: it has gone on past the threshold by as much
  // again. In the reproduction's 130 yield runs to t_end 80000 (10 seeds at each of 13
  // stresses, dt 0.04) the 7 seeds that came to rest after passing 10 did so at strain
  // 10.5-16.1, and every seed that reached 20 kept flowing to t_end.
  double flow_strain = 2.0 * kYieldStrain;
  // Stopped once, below kYieldStrain, the strain has stayed within a band of rest_strain
  // (largest minus smallest sample) over a whole window of rest_window time units, the
  // windows laid end to end from t = 0: a rate of at most 2.5e-6, a fifth of the
  // slowest rate that still counts as flowing over a run of 80000 (1.25e-5). A packing
  // at rest still jiggles by ~1e-3 in strain. In the same 130 runs no seed that met it
  // later left that band, nor passed the threshold (scripts/yield-run-end.py).
  double rest_window = 2000.0;
  double rest_strain = 5e-3;
};

enum class RunDecision : std::uint8_t { Open, Flows, Stopped };
std::string to_string(RunDecision decision);  // "open", "flows", "stopped"

// The rule's memory: the decision so far and the current rest window.
struct RunEndState {
  RunDecision decision = RunDecision::Open;
  double window_time = 0.0;  // time at which the current window began
  double window_min = 0.0;   // the smallest and largest strain in it so far
  double window_max = 0.0;
};

// Folds in the sample at `time` with `strain` (samples in time order, from time 0 with
// strain 0) and returns the decision; a decided state stays decided.
RunDecision update_run_end(RunEndState& state, double time, double strain,
                           const RunEndRule& rule = {});

}  // namespace shearflow
