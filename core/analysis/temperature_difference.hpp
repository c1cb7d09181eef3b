#pragma once

#include <cstddef>
#include <vector>

#include "analysis/statistics.hpp"
#include "spec.hpp"

// Granular temperature difference Delta T across the cell in steady state (Figs. 6, 8, 9):
// from the time-averaged <dv_y^2>(y) profile, bin 0 at the bottom wall.
namespace shearflow::analysis {

enum class Wall { Bottom, Top };

// The 'hot' wall: the vibrated one; without vibration the shearing (top) wall, as in
// the paper's Fig. 6 ("hot shearing boundary and cold stationary boundary").
Wall hot_wall(VibratedWall vibrated);

// Choices: after leaving out excluded_bins next to each wall (default 1, as for Delta:
// the wall-adjacent layer is structured by the rough wall), average the next
// bins_per_side bins at each wall (default 2, about 4 large diameters: the dilated,
// agitated layer of Figs. 8-9 without reaching into the cold bulk).
struct TemperatureDifferenceOptions {
  std::size_t excluded_bins = 1;
  std::size_t bins_per_side = 2;
};

// Delta T = mean of dvy2 over the bins_per_side bins at the hot wall minus that at the
// other wall. With the profile's per-bin standard errors given (same length), the error
// is propagated taking bins as independent; otherwise standard_error is NaN. count is
// the profile's count. Throws std::invalid_argument when the two groups would overlap or
// the lengths differ.
Estimate temperature_difference(const ProfileEstimate& dvy2, Wall hot,
                                const TemperatureDifferenceOptions& options = {});
double temperature_difference(const std::vector<double>& dvy2, Wall hot,
                              const TemperatureDifferenceOptions& options = {});

}  // namespace shearflow::analysis
