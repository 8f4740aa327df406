// Speed of the whole simulator on the default dataset: the paper's 12 poses (6 translations,
// 6 tilts), IK, controller and a rendered 1280x1024 stereo pair per pose (6 mm disk, blur
// 0.7 px, read noise 2 DN). Issue 3's target: <= 3 s for the 12 stereo pairs on 2 cores.
// Without images (what later layers' tests use) for comparison. Writing to disk is not timed:
// it is dominated by fsync.
#include <benchmark/benchmark.h>

#include "tcpcal/sim/simulation.h"

namespace tcpcal {
namespace {

void BM_SimulateDefaultDataset(benchmark::State& state) {
  SimulationOptions options;
  options.render_images = state.range(0) != 0;
  for (auto _ : state) {
    StatusOr<SimulatedDataset> dataset = Simulate(options);
    if (!dataset.ok()) state.SkipWithError(dataset.status().ToString().c_str());
    benchmark::DoNotOptimize(dataset);
  }
}
BENCHMARK(BM_SimulateDefaultDataset)
    ->ArgName("render")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tcpcal

BENCHMARK_MAIN();
