#pragma once

#include <optional>
#include <vector>

// Yield stress sigma_0 of the static packing (Methods, Fig. 1): the smallest applied
// shear stress F / L_x under which the strain keeps growing past 10.
namespace shearflow::analysis {

// One stress-mode run: applied stress and its strain-versus-time curve so far.
// finished: the run has reached its t_end (so a strain below the threshold means it
// stopped); an unfinished run below the threshold is undecided.
struct YieldRun {
  double stress = 0.0;
  std::vector<double> time;
  std::vector<double> strain;
  bool finished = false;
};

enum class YieldOutcome { Flowed, Stopped, Undecided };

// Flowed once |strain| has passed strain_threshold at any time; Stopped when finished
// below it; otherwise Undecided.
YieldOutcome yield_outcome(const YieldRun& run, double strain_threshold = 10.0);

// sigma_0 with its bracket. consistent is false when some stress stopped at or above
// the smallest that flowed (sample-to-sample scatter or runs too short).
struct YieldStressEstimate {
  std::optional<double> sigma_0;          // smallest stress that flowed
  std::optional<double> largest_stopped;  // bracket below (over all stopped runs)
  std::optional<double> smallest_flowed;  // bracket above (= sigma_0)
  bool consistent = true;
};

YieldStressEstimate yield_stress(const std::vector<YieldRun>& runs, double strain_threshold = 10.0);

// What the bisection proposes next.
enum class YieldSearchState {
  Propose,    // run a job at `stress`
  Waiting,    // an undecided run already tests the open bracket: wait for it
  Converged,  // the bracket is narrower than the tolerance
};
struct YieldTrial {
  YieldSearchState state = YieldSearchState::Propose;
  double stress = 0.0;
};

// Options of the bisection: with no run yet it proposes initial_stress; with only
// stopped (flowed) runs it multiplies the largest stopped (divides the smallest flowed)
// by expansion; with both it proposes the midpoint of the bracket, until the bracket
// width is below relative_tolerance * smallest flowed.
struct YieldSearchOptions {
  double initial_stress = 1e-3;
  double expansion = 2.0;
  double relative_tolerance = 0.02;
  double strain_threshold = 10.0;
};

// The next stress to try given the runs so far (flowed, stopped or undecided).
// An undecided run counts as testing its stress: if one lies in the open bracket (or,
// before there is a bracket, at the stress that would be proposed) the answer is Waiting.
// Throws std::invalid_argument on non-positive initial_stress or expansion <= 1.
YieldTrial next_yield_trial(const std::vector<YieldRun>& runs,
                            const YieldSearchOptions& options = {});

}  // namespace shearflow::analysis
