#include "run_end.hpp"

#include <algorithm>
#include <cmath>

namespace shearflow {

std::string to_string(RunDecision decision) {
  switch (decision) {
    case RunDecision::Open:
      return "open";
    case RunDecision::Flows:
      return "flows";
    case RunDecision::Stopped:
      return "stopped";
  }
  return "open";
}

RunDecision update_run_end(RunEndState& state, double time, double strain, const RunEndRule& rule) {
  if (state.decision != RunDecision::Open) return state.decision;
  if (std::abs(strain) >= rule.flow_strain) return state.decision = RunDecision::Flows;
  state.window_min = std::min(state.window_min, strain);
  state.window_max = std::max(state.window_max, strain);
  // Sample times are step * dt: a window of 2000 may end at 1999.9999999999 (the 1e-9).
  if (time - state.window_time < rule.rest_window * (1.0 - 1e-9)) return state.decision;
  if (std::abs(strain) < kYieldStrain && state.window_max - state.window_min < rule.rest_strain) {
    return state.decision = RunDecision::Stopped;
  }
  state.window_time = time;
  state.window_min = state.window_max = strain;
  return state.decision;
}

}  // namespace shearflow
