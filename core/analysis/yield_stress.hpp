#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/statistics.hpp"
#include "run_end.hpp"

// Yield stress sigma_0 of the static packing (Methods, Fig. 1): "the minimum shear stress
// above which the shear strain continues to increase beyond gamma = 10", applied as
// F / L_x on the top wall. Each seed is classified on its own strain curve; a stress's
// outcome follows from its seeds; sigma_0 and its bracket rest on decided stresses only.
namespace shearflow::analysis {

// The late strain rate is fitted over the last quarter of a run, t >= (1 - 0.25) t_end.
inline constexpr double kYieldLateFraction = 0.25;

// One seed's stress-mode run as the classification needs it, folded in sample by sample
// (the server keeps one per job as a projection): the largest |strain| so far, the last
// sample, and the line strain(t) over the late window t >= late_start.
struct YieldRun {
  double stress = 0.0;
  std::int64_t seed = 0;
  double late_start = 0.0;  // (1 - kYieldLateFraction) t_end
  bool finished = false;    // the run has reached its t_end (no job of the seed pending)
  // The run ended before its t_end, decided by the engine's rule (spec end_at = decided,
  // core/run_end.hpp): it flowed to RunEndRule::flow_strain or came to rest below the
  // threshold. Its late window may hold no sample; its last strain says which it was.
  bool ended_early = false;
  std::size_t samples = 0;
  double last_time = 0.0;
  double last_strain = 0.0;
  double max_abs_strain = 0.0;
  RunningLine late;  // strain against time over t >= late_start

  // Folds in one sample (any order; the last is the one of largest time).
  void add(double time, double strain);
};

// A run of a seed with t_end from its curve so far (time ascending or not).
// Throws std::invalid_argument when time and strain differ in length or t_end <= 0.
YieldRun yield_run(double stress, std::int64_t seed, double t_end, const std::vector<double>& time,
                   const std::vector<double>& strain, bool finished);

// The words are the served outcomes (docs/API.md, curves/strain).
enum class YieldOutcome { Flows, Stopped, Undecided };
std::string to_string(YieldOutcome outcome);

// When a seed flows, when it has stopped. Paper, Methods: sigma_0 is "the minimum shear
// stress above which the shear strain continues to increase beyond gamma = 10"; so a seed
// flows when its strain passes the threshold and goes on increasing, and one that passes
// it and then comes to rest has stopped (near sigma_0 some do, at strain 10.5-12). Both
// are read off the finished run, from its late strain rate r (the slope of the line over
// the late window, >= min_late_samples samples); F = strain_threshold / (horizon t_end)
// is a tenth of the slowest mean rate that reaches the threshold within the run.
//  Flows:   the run is finished, |strain| has passed the threshold, and r >= F: it still
//           gains a tenth of the threshold per run length.
//  Stopped: the run is finished and r is so small that the seed comes to no further
//           strain that matters. Below the threshold, at r it would not gain the strain
//           it lacks within horizon times its duration: |r| < (strain_threshold -
//           |strain(t_end)|) / (horizon t_end), at most F. Past the threshold (arrested):
//           |r| < F / horizon, a hundredth of the threshold per run length.
//  Undecided: neither (running, creeping, or too few late samples). Never counted
//           stopped or flowing: a running seed past the threshold stays undecided until
//           its run ends, since it may still come to rest.
// A run that ended early (end_at decided) was decided by the engine's RunEndRule on every
// sample: it flows when its |strain| reached the rule's flow_strain, and has stopped when
// it ended below the threshold (its strain still over the rule's rest window).
struct YieldCriterion {
  double strain_threshold = kYieldStrain;
  double horizon = 10.0;
  std::size_t min_late_samples = 10;
};

struct SeedOutcome {
  std::int64_t seed = 0;
  YieldOutcome outcome = YieldOutcome::Undecided;
  double final_strain = 0.0;      // strain at the last sample (NaN without samples)
  double late_strain_rate = 0.0;  // slope over the late window (NaN when not fitted)
  double rate_bound = 0.0;        // the Stopped bound on |late_strain_rate| (NaN without samples)
  double flow_rate_bound = 0.0;   // F: a seed past the threshold flows at late_strain_rate >= F
  bool ended_early = false;       // decided by the engine's RunEndRule (YieldRun::ended_early)
};

SeedOutcome classify_seed(const YieldRun& run, const YieldCriterion& criterion = {});

// Rule for a stress from its n seeds: Flows when at least half flow (the median packing
// flows); Stopped when more than half have stopped; otherwise Undecided. Flowing and
// stopped seeds stay so, so a decided stress stays decided as its undecided seeds
// resolve, and an undecided stress always has an undecided seed (no tie is left open).
YieldOutcome stress_outcome(std::size_t flows, std::size_t stopped, std::size_t undecided);

struct StressOutcome {
  double stress = 0.0;
  YieldOutcome outcome = YieldOutcome::Undecided;
  std::size_t flows = 0;
  std::size_t stopped = 0;
  std::size_t undecided = 0;
  bool pending = false;  // some undecided seed is still running (waiting can decide it)
  std::vector<SeedOutcome> seeds;
};

// One stress from the runs of its seeds (all at that stress; Undecided with none).
// Throws std::invalid_argument when a run's stress differs.
StressOutcome classify_stress(double stress, const std::vector<YieldRun>& seeds,
                              const YieldCriterion& criterion = {});

// The runs grouped by their (exact) stress, ascending, each classified.
std::vector<StressOutcome> classify_stresses(const std::vector<YieldRun>& runs,
                                             const YieldCriterion& criterion = {});

// sigma_0 with its bracket, from the decided stresses only. consistent is false when
// some stress stopped at or above the smallest that flows (scatter or too few seeds).
struct YieldStressEstimate {
  std::optional<double> sigma_0;          // smallest stress that flows
  std::optional<double> largest_stopped;  // bracket below (over all stopped stresses)
  std::optional<double> smallest_flowed;  // bracket above (= sigma_0)
  std::vector<double> open_stresses;      // the undecided stresses, ascending
  bool consistent = true;
};

YieldStressEstimate yield_stress(const std::vector<StressOutcome>& stresses);

// What the bisection proposes next.
enum class YieldSearchState {
  Propose,    // run a job at `stress`
  Waiting,    // an undecided stress with running seeds tests the open bracket: wait
  Extend,     // an undecided stress whose seeds all ended tests it: rerun them to a later t_end
  Converged,  // the bracket is narrower than the tolerance
};
struct YieldTrial {
  YieldSearchState state = YieldSearchState::Propose;
  double stress = 0.0;
};

// Options of the bisection: with no stress decided it proposes initial_stress; with only
// stopped (flowing) stresses it multiplies the largest stopped (divides the smallest
// flowing) by expansion; with both it proposes the midpoint of the bracket, until the
// bracket width is below relative_tolerance * smallest flowing.
struct YieldSearchOptions {
  double initial_stress = 1e-3;
  double expansion = 2.0;
  double relative_tolerance = 0.02;
  YieldCriterion criterion;
};

// The next stress to try given the stresses so far. An undecided stress counts as testing
// its stress: if one lies in the open bracket (or, before there is a bracket, at the
// stress that would be proposed) the answer is Waiting (seeds still running) or Extend.
// Throws std::invalid_argument on non-positive initial_stress or expansion <= 1.
YieldTrial next_yield_trial(const std::vector<StressOutcome>& stresses,
                            const YieldSearchOptions& options = {});

}  // namespace shearflow::analysis
