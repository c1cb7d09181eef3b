// Writes seed inputs for fuzz_checkpoint: real checkpoints of small runs (the first
// byte is the target's envelope flag), one per protocol and drive mode, and one of each
// later planar format: a yield run that ends once decided (5), a run observed at another
// interval than the default (6).
#include <fstream>
#include <iostream>
#include <string>

#include "simulation.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_checkpoint_seed DIR\n";
    return 2;
  }
  const std::string directory = argv[1];
  shearflow::ExperimentSpec shear;
  shear.phi = 0.85;
  shear.seed = 1;
  shear.L_y = 8.0;
  shear.aspect = 1.0;
  shear.bin_height = 2.0;
  shear.t_end = 1.0;
  shear.sample_interval = 0.25;
  shear.u = 0.1;
  shearflow::ExperimentSpec vibrated = shear;
  vibrated.omega = 1.0;
  vibrated.vibrated_wall = shearflow::VibratedWall::Bottom;
  shearflow::ExperimentSpec stress = shear;
  stress.u = 0.0;
  stress.mode = shearflow::DriveMode::Stress;
  stress.stress = 0.001;
  shearflow::ExperimentSpec wave = shear;
  wave.u = 0.0;
  wave.protocol = shearflow::Protocol::ShearWave;
  shearflow::ExperimentSpec glass = wave;
  glass.protocol = shearflow::Protocol::Glass;
  glass.temperatures = {0.01, 0.005};
  glass.temperature_interval = 0.5;
  glass.equilibration_time = 0.25;
  shearflow::ExperimentSpec decided = stress;
  decided.end_at = shearflow::RunEnd::Decided;
  shearflow::ExperimentSpec observed = shear;
  observed.observation_interval = 0.5;
  int count = 0;
  for (const auto& spec : {shear, vibrated, stress, wave, glass, decided, observed}) {
    shearflow::Simulation simulation(spec);
    simulation.advance(37, {});  // mid-interval: the running sums are not empty
    const auto bytes = simulation.checkpoint();
    for (const char flag : {'\0', '\1'}) {
      std::ofstream out(directory + "/checkpoint-" + std::to_string(count++), std::ios::binary);
      out.put(flag);
      out.write(reinterpret_cast<const char*>(bytes.data()),
                static_cast<std::streamsize>(bytes.size()));
    }
  }
  std::cout << "wrote " << count << " checkpoint seeds to " << directory << "\n";
  return 0;
}
