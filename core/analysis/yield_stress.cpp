#include "analysis/yield_stress.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

void YieldRun::add(double time, double strain) {
  if (samples == 0 || time >= last_time) {
    last_time = time;
    last_strain = strain;
  }
  ++samples;
  max_abs_strain = std::max(max_abs_strain, std::abs(strain));
  if (time >= late_start) late.add(time, strain);
}

YieldRun yield_run(double stress, std::int64_t seed, double t_end, const std::vector<double>& time,
                   const std::vector<double>& strain, bool finished) {
  if (time.size() != strain.size()) {
    throw std::invalid_argument("yield_run: " + std::to_string(time.size()) + " times but " +
                                std::to_string(strain.size()) + " strains");
  }
  if (!(t_end > 0.0)) {
    throw std::invalid_argument("yield_run: t_end = " + std::to_string(t_end) + " is not positive");
  }
  YieldRun run;
  run.stress = stress;
  run.seed = seed;
  run.late_start = (1.0 - kYieldLateFraction) * t_end;
  run.finished = finished;
  for (std::size_t i = 0; i < time.size(); ++i) run.add(time[i], strain[i]);
  return run;
}

std::string to_string(YieldOutcome outcome) {
  switch (outcome) {
    case YieldOutcome::Flows:
      return "flows";
    case YieldOutcome::Stopped:
      return "stopped";
    case YieldOutcome::Undecided:
      return "undecided";
  }
  return "undecided";
}

SeedOutcome classify_seed(const YieldRun& run, const YieldCriterion& criterion) {
  SeedOutcome result;
  result.seed = run.seed;
  result.final_strain = run.samples > 0 ? run.last_strain : kNaN;
  result.late_strain_rate =
      run.late.count >= 2 && run.late.m_xx > 0.0 ? run.late.fit().slope : kNaN;
  const bool sampled = run.samples > 0 && run.last_time > 0.0;
  const bool passed = run.max_abs_strain > criterion.strain_threshold;
  result.flow_rate_bound =
      sampled ? criterion.strain_threshold / (criterion.horizon * run.last_time) : kNaN;
  result.rate_bound = !sampled ? kNaN
                      : passed ? result.flow_rate_bound / criterion.horizon
                               : (criterion.strain_threshold - std::abs(run.last_strain)) /
                                     (criterion.horizon * run.last_time);
  result.outcome = YieldOutcome::Undecided;
  result.ended_early = run.ended_early;
  if (run.finished && run.ended_early) {
    if (run.max_abs_strain >= RunEndRule{}.flow_strain) {
      result.outcome = YieldOutcome::Flows;
    } else if (std::abs(run.last_strain) < criterion.strain_threshold) {
      result.outcome = YieldOutcome::Stopped;
    }
    return result;
  }
  if (!run.finished || run.late.count < criterion.min_late_samples) return result;
  // The late rate in the direction of the strain (the stress may be applied in -x).
  const double rate = run.last_strain < 0.0 ? -result.late_strain_rate : result.late_strain_rate;
  if (passed && rate >= result.flow_rate_bound) {
    result.outcome = YieldOutcome::Flows;
  } else if (std::abs(result.late_strain_rate) < result.rate_bound) {
    result.outcome = YieldOutcome::Stopped;
  }
  return result;
}

YieldOutcome stress_outcome(std::size_t flows, std::size_t stopped, std::size_t undecided) {
  const std::size_t seeds = flows + stopped + undecided;
  if (seeds == 0) return YieldOutcome::Undecided;
  if (2 * flows >= seeds) return YieldOutcome::Flows;
  if (2 * stopped > seeds) return YieldOutcome::Stopped;
  return YieldOutcome::Undecided;
}

StressOutcome classify_stress(double stress, const std::vector<YieldRun>& seeds,
                              const YieldCriterion& criterion) {
  StressOutcome result;
  result.stress = stress;
  for (const auto& run : seeds) {
    if (run.stress != stress) {
      throw std::invalid_argument("classify_stress: seed " + std::to_string(run.seed) +
                                  " ran at stress " + std::to_string(run.stress) + ", not " +
                                  std::to_string(stress));
    }
    const SeedOutcome seed = classify_seed(run, criterion);
    switch (seed.outcome) {
      case YieldOutcome::Flows:
        ++result.flows;
        break;
      case YieldOutcome::Stopped:
        ++result.stopped;
        break;
      case YieldOutcome::Undecided:
        ++result.undecided;
        result.pending = result.pending || !run.finished;
        break;
    }
    result.seeds.push_back(seed);
  }
  result.outcome = stress_outcome(result.flows, result.stopped, result.undecided);
  return result;
}

std::vector<StressOutcome> classify_stresses(const std::vector<YieldRun>& runs,
                                             const YieldCriterion& criterion) {
  std::map<double, std::vector<YieldRun>> by_stress;
  for (const auto& run : runs) by_stress[run.stress].push_back(run);
  std::vector<StressOutcome> result;
  for (const auto& [stress, seeds] : by_stress) {
    result.push_back(classify_stress(stress, seeds, criterion));
  }
  return result;
}

YieldStressEstimate yield_stress(const std::vector<StressOutcome>& stresses) {
  YieldStressEstimate estimate;
  for (const auto& stress : stresses) {
    switch (stress.outcome) {
      case YieldOutcome::Flows:
        if (!estimate.smallest_flowed || stress.stress < *estimate.smallest_flowed) {
          estimate.smallest_flowed = stress.stress;
        }
        break;
      case YieldOutcome::Stopped:
        if (!estimate.largest_stopped || stress.stress > *estimate.largest_stopped) {
          estimate.largest_stopped = stress.stress;
        }
        break;
      case YieldOutcome::Undecided:
        estimate.open_stresses.push_back(stress.stress);
        break;
    }
  }
  std::sort(estimate.open_stresses.begin(), estimate.open_stresses.end());
  estimate.sigma_0 = estimate.smallest_flowed;
  if (estimate.smallest_flowed && estimate.largest_stopped) {
    estimate.consistent = *estimate.largest_stopped < *estimate.smallest_flowed;
  }
  return estimate;
}

YieldTrial next_yield_trial(const std::vector<StressOutcome>& stresses,
                            const YieldSearchOptions& options) {
  if (!(options.initial_stress > 0.0)) {
    throw std::invalid_argument("next_yield_trial: initial_stress = " +
                                std::to_string(options.initial_stress) + " is not positive");
  }
  if (!(options.expansion > 1.0)) {
    throw std::invalid_argument(
        "next_yield_trial: expansion = " + std::to_string(options.expansion) + " is not above 1");
  }
  const YieldStressEstimate estimate = yield_stress(stresses);
  std::vector<const StressOutcome*> open;
  for (const auto& stress : stresses) {
    if (stress.outcome == YieldOutcome::Undecided) open.push_back(&stress);
  }
  // An open stress that tests the question: wait for its running seeds, or extend them.
  auto wait_or_extend = [](const StressOutcome& stress) {
    return YieldTrial{stress.pending ? YieldSearchState::Waiting : YieldSearchState::Extend,
                      stress.stress};
  };
  auto open_where = [&](auto&& tests) -> const StressOutcome* {
    const StressOutcome* found = nullptr;
    for (const auto* stress : open) {
      if (!tests(stress->stress)) continue;
      if (!found || (stress->pending && !found->pending)) found = stress;
    }
    return found;
  };
  auto propose_unless_open = [&](double stress) {
    const StressOutcome* at = open_where(
        [&](double s) { return std::abs(s - stress) <= options.relative_tolerance * stress; });
    return at ? wait_or_extend(*at) : YieldTrial{YieldSearchState::Propose, stress};
  };

  const auto& low = estimate.largest_stopped;
  const auto& high = estimate.smallest_flowed;
  if (!low && !high) {
    // Nothing decided yet: start at the initial stress, or wait for the open stresses.
    if (!open.empty()) return wait_or_extend(*open_where([](double) { return true; }));
    return {YieldSearchState::Propose, options.initial_stress};
  }
  if (!high) return propose_unless_open(*low * options.expansion);
  if (!low) return propose_unless_open(*high / options.expansion);

  // A bracket. When it is inverted (scatter), bisect between the smallest flowing and
  // the largest stopped below it, if any; otherwise expand downwards.
  double below = *low;
  if (below >= *high) {
    bool found = false;
    for (const auto& stress : stresses) {
      if (stress.outcome == YieldOutcome::Stopped && stress.stress < *high &&
          (!found || stress.stress > below)) {
        below = stress.stress;
        found = true;
      }
    }
    if (!found) return propose_unless_open(*high / options.expansion);
  }
  if (*high - below <= options.relative_tolerance * *high) {
    return {YieldSearchState::Converged, *high};
  }
  if (const StressOutcome* inside = open_where([&](double s) { return s > below && s < *high; })) {
    return wait_or_extend(*inside);
  }
  return {YieldSearchState::Propose, 0.5 * (below + *high)};
}

}  // namespace shearflow::analysis
