// Micro-benchmarks of the hot loop (Google Benchmark; a program, not a test): the
// force loop on each kernel the CPU has, the neighbour-list build and its per-step
// rebuild check, on the paper's standard system (L_y 72.7) and at four times its
// height (L_y 290.8, sixteen times the particles), sheared for 1000 steps first.
//   build/bin/shearflow-kernel-bench [--benchmark_filter=PairLoop]
#include <benchmark/benchmark.h>

#include <map>

#include "force_compute.hpp"
#include "neighbor_list.hpp"
#include "observables.hpp"
#include "particle_system.hpp"
#include "simulation.hpp"

namespace shearflow {
namespace {

// The standard system at height L_y = 72.7 * scale, after 1000 steps of shear at u 0.364.
const ParticleSystem& sheared_system(int scale) {
  static std::map<int, ParticleSystem> systems;
  auto found = systems.find(scale);
  if (found != systems.end()) return found->second;
  ExperimentSpec spec;
  spec.phi = 0.90;
  spec.u = 0.364;
  spec.b_n = 0.0375;
  spec.L_y = 72.7 * scale;
  spec.aspect = 0.25;
  spec.seed = 1;
  spec.t_end = 10.0;
  Simulation simulation(spec);
  simulation.advance(1000, {});
  return systems.emplace(scale, simulation.system()).first->second;
}

void BM_PairLoop(benchmark::State& state) {
  const auto kernel = static_cast<PairKernel>(state.range(0));
  if (!ForceCompute::available(kernel)) {
    state.SkipWithError("kernel not available on this CPU");
    return;
  }
  ParticleSystem system = sheared_system(static_cast<int>(state.range(1)));
  NeighborList list;
  list.build(system);
  const ForceCompute forces(0.0375, kernel);
  for (auto _ : state) {
    forces.compute(system, list);
    benchmark::DoNotOptimize(system.fx.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(to_string(kernel));
  state.counters["pairs"] = static_cast<double>(list.pair_count());
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(system.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_PairLoopObserved(benchmark::State& state) {
  const auto kernel = static_cast<PairKernel>(state.range(0));
  if (!ForceCompute::available(kernel)) {
    state.SkipWithError("kernel not available on this CPU");
    return;
  }
  ParticleSystem system = sheared_system(static_cast<int>(state.range(1)));
  NeighborList list;
  list.build(system);
  const ForceCompute forces(0.0375, kernel);
  for (auto _ : state) benchmark::DoNotOptimize(forces.compute_observed(system, list));
  state.SetLabel(to_string(kernel));
}

void BM_NeighborBuild(benchmark::State& state) {
  ParticleSystem system = sheared_system(static_cast<int>(state.range(0)));
  NeighborList list;
  for (auto _ : state) {
    list.build(system);
    benchmark::DoNotOptimize(list.first.data());
  }
  state.counters["pairs"] = static_cast<double>(list.pair_count());
}

void BM_NeedsRebuild(benchmark::State& state) {
  ParticleSystem system = sheared_system(static_cast<int>(state.range(0)));
  NeighborList list;
  list.build(system);
  for (std::size_t i = 0; i < system.size(); ++i) system.x[i] += 0.01 * (i % 7);
  for (auto _ : state) benchmark::DoNotOptimize(list.needs_rebuild(system));
}

// One observation of the sheared state (the bin profiles, the packing fraction per bin
// and the stress sums), as the engine adds every observation stride; walls excluded
// from the bulk as the engine does (the last particles are the walls').
void BM_Observe(benchmark::State& state) {
  const int scale = static_cast<int>(state.range(0));
  const ParticleSystem& system = sheared_system(scale);
  ExperimentSpec spec;
  spec.phi = 0.90;
  spec.u = 0.364;
  spec.L_y = 72.7 * scale;
  spec.aspect = 0.25;
  std::size_t bulk = 0;
  while (bulk < system.size() && !system.is_wall(bulk)) ++bulk;
  const SampleAccumulator accumulator(spec, bulk);
  SampleSums sums;
  sums.reset(accumulator.bins(), accumulator.phase_bins());
  const PairObservables pairs;
  for (auto _ : state) {
    accumulator.add(sums, system, pairs, 0.0, 0.0, 1.0);
    benchmark::DoNotOptimize(sums.area.data());
  }
  state.counters["particles_per_s"] = benchmark::Counter(
      static_cast<double>(system.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void kernels_and_sizes(benchmark::internal::Benchmark* b) {
  for (int scale : {1, 4}) {
    for (PairKernel kernel : {PairKernel::Scalar, PairKernel::Avx2, PairKernel::Avx512}) {
      b->Args({static_cast<long>(kernel), scale});
    }
  }
}

BENCHMARK(BM_PairLoop)->Apply(kernels_and_sizes);
BENCHMARK(BM_PairLoopObserved)->Apply(kernels_and_sizes);
BENCHMARK(BM_NeighborBuild)->Arg(1)->Arg(4);
BENCHMARK(BM_NeedsRebuild)->Arg(1)->Arg(4);
BENCHMARK(BM_Observe)->Arg(1)->Arg(4);

}  // namespace
}  // namespace shearflow

BENCHMARK_MAIN();
