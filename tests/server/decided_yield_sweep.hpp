#pragma once

#include <nlohmann/json.hpp>
#include <vector>

namespace shearflow::testing {

// A yield sweep whose runs end once decided (end_at decided) in the small cell of core's
// RunEnd tests (198 disks, dt 0.04): 5e-4 comes to rest by t ~ 4000, 4e-3 flows to
// strain 20 by t ~ 2500, of t_end 100000.
inline nlohmann::json decided_yield_sweep(const std::vector<double>& stresses, int seeds) {
  return nlohmann::json{{"name", "yield, ended once decided"},
                        {"base",
                         {{"phi", 0.9},
                          {"L_y", 16.0},
                          {"aspect", 0.6},
                          {"dt", 0.04},
                          {"mode", "stress"},
                          {"t_end", 100000.0},
                          {"sample_interval", 20.0},
                          {"end_at", "decided"}}},
                        {"grid", {{"stress", stresses}}},
                        {"seeds", seeds}};
}

}  // namespace shearflow::testing
