#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "analysis/statistics.hpp"
#include "spec.hpp"

// Granular temperature difference Delta T across the cell in steady state (Figs. 6, 8, 9):
// from the time-averaged <dv_y^2>(y) profile, bin 0 at the bottom wall; and the threshold
// Delta T_0 between steady linear and stable nonlinear velocity profiles (Discussion).
namespace shearflow::analysis {

enum class Wall { Bottom, Top };

// The 'hot' wall: the vibrated one; without vibration the shearing (top) wall, as in
// the paper's Fig. 6 ("hot shearing boundary and cold stationary boundary").
Wall hot_wall(VibratedWall vibrated);

// Which bins enter: after leaving out excluded_bins next to each wall (default 1, as
// for Delta: the wall-adjacent layer, about 2 large diameters, holds the particles that
// touch the rough wall and is structured by it; at a vibrated wall it also holds the
// band of height ~ 2 A swept by the wall particles, which push their neighbours in step
// with the wall), average the next bins_per_side bins at each wall (default 2, about 4
// large diameters: the dilated, agitated layer of Figs. 8-9 without reaching into the
// cold bulk). include_hot_wall_bin adds the excluded bins at the hot wall to its group
// (bins 0..excluded + per_side - 1 there), e.g. to see how much the layer touching the
// vibrated wall carries; the cold wall's group is unchanged.
struct TemperatureDifferenceOptions {
  std::size_t excluded_bins = 1;
  std::size_t bins_per_side = 2;
  bool include_hot_wall_bin = false;
};

// Delta T = mean of <dv_y^2> over the hot wall's bins minus the mean over the cold
// wall's. Either temperature profile may be given (Sample::dvy2 or dvy2_phase). With the
// profile's per-bin standard errors given (same length), the error is propagated taking
// bins as independent; otherwise standard_error is NaN. count is the profile's count.
// Throws std::invalid_argument when the two groups would overlap or the lengths differ.
Estimate temperature_difference(const ProfileEstimate& dvy2, Wall hot,
                                const TemperatureDifferenceOptions& options = {});
double temperature_difference(const std::vector<double>& dvy2, Wall hot,
                              const TemperatureDifferenceOptions& options = {});

// One vibrated point for Delta T_0: its Delta T and whether its steady velocity
// profile is nonlinear (e.g. <Delta>_y against the linear profile u y / L_y at or above
// the t_l threshold, resolved above its noise floor) or linear.
struct ProfileShapePoint {
  double delta_T = 0.0;
  bool nonlinear = false;
};

// The bracket of Delta T_0: the largest Delta T whose steady profile is linear and the
// smallest whose profile is nonlinear. consistent when every linear point lies below
// every nonlinear one (largest_linear < smallest_nonlinear, or one side empty). Points
// with a non-finite Delta T are left out.
struct TemperatureThreshold {
  std::optional<double> largest_linear;
  std::optional<double> smallest_nonlinear;
  bool consistent = true;
};
TemperatureThreshold temperature_threshold(const std::vector<ProfileShapePoint>& points);

}  // namespace shearflow::analysis
