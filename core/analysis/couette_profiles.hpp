#pragma once

#include <cstddef>
#include <vector>

#include "analysis/statistics.hpp"

// The Couette cell's time-averaged profiles (the paper's Fig. 14) over rotation windows,
// averaged over seeds, and the width of the shear band at the inner ring.
namespace shearflow::analysis {

// A closed window of rotations of the inner ring, [from_rotation, to_rotation]
// (rotations = Omega t / 2 pi).
struct RotationWindow {
  double from_rotation = 0.0;
  double to_rotation = 0.0;
  bool contains(double rotations) const {
    return rotations >= from_rotation && rotations <= to_rotation;
  }
};

// The paper's two windows (Fig. 14): rotations 20-80 and 60-80.
std::vector<RotationWindow> default_rotation_windows();

// What the profiles need of one Couette sample: its rotations and per radial bin (bin 0
// at the inner ring) <v_theta>, <dv_theta^2> (the variance about the mean flow) and phi.
struct CouetteProfileSample {
  double rotations = 0.0;
  std::vector<double> v_theta;
  std::vector<double> dv_theta2;
  std::vector<double> phi;
};

// How the band is measured: the distance from the inner ring at which <v_theta>_t /
// (Omega R_1) first falls below `fraction` (linear between bin centres), and the decay
// length xi of an exponential <v_theta>_t / (Omega R_1) = A exp(-x / xi), fitted by least
// squares on the log over the bins from the inner ring while the ratio stays >= `fit_floor`.
struct BandOptions {
  double fraction = 0.1;
  double fit_floor = 0.01;
};

// The averages over one window: each seed's samples in the window are averaged (plain
// mean), then the per-seed averages over seeds (standard error: between seeds /
// sqrt(seeds), NaN with one). band_width and decay_length are the seeds' mean of each
// seed's own value, with that error; count = seeds whose profile has one (NaN mean when
// none: the ratio never falls below the fraction inside the cell, or too few bins for a fit).
struct CouetteWindowProfiles {
  RotationWindow window;
  std::size_t seeds = 0;              // seeds with at least one sample in the window
  ProfileEstimate v_theta_over_ring;  // <v_theta>_t / (Omega R_1)
  ProfileEstimate dv_theta2;          // <dv_theta^2>_t
  ProfileEstimate phi;
  Estimate band_width;    // in small diameters, from the inner ring (BandOptions::fraction)
  Estimate decay_length;  // xi in small diameters (BandOptions::fit_floor)
};

// `distance`: each bin centre's distance from the inner ring (R_1), ascending; every
// sample's profiles have that many bins. ring_speed = Omega R_1 (nonzero). A window that
// no seed reaches gives seeds 0 and empty profiles. Throws std::invalid_argument for a
// profile of another length, ring_speed 0, a window with to < from, or options out of
// (0, 1).
CouetteWindowProfiles couette_window_profiles(
    const std::vector<std::vector<CouetteProfileSample>>& seeds, const RotationWindow& window,
    const std::vector<double>& distance, double ring_speed, const BandOptions& options = {});

// The distance at which `ratio` (ascending distance) first falls below `fraction`,
// interpolated linearly from the bin before; NaN when it never does. A profile that starts
// below the fraction gives the first bin's distance.
double band_width(const std::vector<double>& distance, const std::vector<double>& ratio,
                  double fraction);

// The decay length xi of ratio = A exp(-distance / xi) over the leading bins with ratio >=
// fit_floor; NaN with fewer than 3 such bins or a slope >= 0 (no decay).
double decay_length(const std::vector<double>& distance, const std::vector<double>& ratio,
                    double fit_floor);

}  // namespace shearflow::analysis
