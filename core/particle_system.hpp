#pragma once

#include <cstdint>
#include <vector>

namespace shearflow {

// Planar walls, or (geometry couette) the rings: InnerRing r < R_1, OuterRing r > R_2.
enum class ParticleRole : std::uint8_t {
  Bulk = 0,
  BottomWall = 1,
  TopWall = 2,
  InnerRing = 3,
  OuterRing = 4
};

// The particles' state in contiguous arrays (structure of arrays), and the box.
// x is periodic with period L_x; y is periodic only while the packing is prepared.
struct ParticleSystem {
  double box_x = 0.0;  // L_x
  double box_y = 0.0;  // periodic height during preparation
  double y_low = 0.0;  // lower edge of the preparation box
  bool periodic_y = true;

  std::vector<double> x, y;
  std::vector<double> vx, vy;
  std::vector<double> fx, fy;
  // Angular velocity and torque about z: zero, and untouched, without dynamic friction
  // (b_t = 0); wall particles do not rotate (the planar walls translate), the Couette
  // inner ring's spin at Omega with their ring (RingDrive), the outer ring's not at all.
  std::vector<double> omega, torque;
  std::vector<double> diameter;
  std::vector<ParticleRole> role;

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  bool is_wall(std::size_t i) const { return role[i] != ParticleRole::Bulk; }
  std::size_t count(ParticleRole r) const;
};

}  // namespace shearflow
