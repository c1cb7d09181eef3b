#include "analysis/yield_stress.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

YieldOutcome yield_outcome(const YieldRun& run, double strain_threshold) {
  for (double strain : run.strain) {
    if (std::abs(strain) > strain_threshold) return YieldOutcome::Flowed;
  }
  return run.finished ? YieldOutcome::Stopped : YieldOutcome::Undecided;
}

YieldStressEstimate yield_stress(const std::vector<YieldRun>& runs, double strain_threshold) {
  YieldStressEstimate estimate;
  for (const auto& run : runs) {
    switch (yield_outcome(run, strain_threshold)) {
      case YieldOutcome::Flowed:
        if (!estimate.smallest_flowed || run.stress < *estimate.smallest_flowed) {
          estimate.smallest_flowed = run.stress;
        }
        break;
      case YieldOutcome::Stopped:
        if (!estimate.largest_stopped || run.stress > *estimate.largest_stopped) {
          estimate.largest_stopped = run.stress;
        }
        break;
      case YieldOutcome::Undecided:
        break;
    }
  }
  estimate.sigma_0 = estimate.smallest_flowed;
  if (estimate.smallest_flowed && estimate.largest_stopped) {
    estimate.consistent = *estimate.largest_stopped < *estimate.smallest_flowed;
  }
  return estimate;
}

YieldTrial next_yield_trial(const std::vector<YieldRun>& runs, const YieldSearchOptions& options) {
  if (!(options.initial_stress > 0.0)) {
    throw std::invalid_argument("next_yield_trial: initial_stress = " +
                                std::to_string(options.initial_stress) + " is not positive");
  }
  if (!(options.expansion > 1.0)) {
    throw std::invalid_argument(
        "next_yield_trial: expansion = " + std::to_string(options.expansion) + " is not above 1");
  }
  const YieldStressEstimate estimate = yield_stress(runs, options.strain_threshold);
  std::vector<double> undecided;
  for (const auto& run : runs) {
    if (yield_outcome(run, options.strain_threshold) == YieldOutcome::Undecided) {
      undecided.push_back(run.stress);
    }
  }
  auto pending_in = [&](double low, double high) {
    return std::any_of(undecided.begin(), undecided.end(),
                       [&](double s) { return s > low && s < high; });
  };
  auto pending_at = [&](double stress) {
    return std::any_of(undecided.begin(), undecided.end(), [&](double s) {
      return std::abs(s - stress) <= options.relative_tolerance * stress;
    });
  };
  auto propose_unless_pending = [&](double stress) {
    return pending_at(stress) ? YieldTrial{YieldSearchState::Waiting, stress}
                              : YieldTrial{YieldSearchState::Propose, stress};
  };

  const auto& low = estimate.largest_stopped;
  const auto& high = estimate.smallest_flowed;
  if (!low && !high) {
    // Nothing decided yet: start at the initial stress, or wait for the runs pending.
    if (!undecided.empty()) return {YieldSearchState::Waiting, undecided.front()};
    return {YieldSearchState::Propose, options.initial_stress};
  }
  if (!high) return propose_unless_pending(*low * options.expansion);
  if (!low) return propose_unless_pending(*high / options.expansion);

  // A bracket. When it is inverted (scatter), bisect between the smallest flowed and
  // the largest stopped below it, if any; otherwise expand downwards.
  double below = *low;
  if (below >= *high) {
    bool found = false;
    for (const auto& run : runs) {
      if (yield_outcome(run, options.strain_threshold) == YieldOutcome::Stopped &&
          run.stress < *high && (!found || run.stress > below)) {
        below = run.stress;
        found = true;
      }
    }
    if (!found) return propose_unless_pending(*high / options.expansion);
  }
  if (*high - below <= options.relative_tolerance * *high) {
    return {YieldSearchState::Converged, *high};
  }
  if (pending_in(below, *high)) return {YieldSearchState::Waiting, 0.5 * (below + *high)};
  return {YieldSearchState::Propose, 0.5 * (below + *high)};
}

}  // namespace shearflow::analysis
