// Timings of the simulator's per-frame step with and without its colour view (docs/
// simulator.md, "Colour"): the paper's camera (640 x 480) on the city panorama with the
// default image noise, the scripted head. Colour on adds the colour remap of each band and
// the effects on three channels; the grey frame is the same either way.
//
// Run: build/bench/vantage_bench --benchmark_filter=Simulator
// --benchmark_enable_random_interleaving=true. Each Step iteration is one Simulator::next
// (rendering, effects, sensor samples), each Render iteration one PanoramaCamera render at
// a fixed view; the median of 10 repetitions of 200 is reported, wall time (the renderer
// runs on OpenCV's worker threads).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "core/sensor/panorama.h"
#include "core/sim/simulator.h"

namespace vantage {
namespace {

void simulatorStep(benchmark::State& state, bool colour) {
  SimulatorOptions o;
  o.panoramaPath = std::string(VANTAGE_DATA_DIR) + "/city.exr";
  o.durationSec = 600.0;
  o.renderColour = colour;
  try {
    Simulator sim(o);
    SourceStep step;
    sim.next(step);  // builds the colour pyramid outside the timing
    for (auto _ : state) {
      if (!sim.next(step)) sim.seek(0);
      benchmark::DoNotOptimize(step.image.data);
    }
    state.counters["colour"] = step.colour.empty() ? 0 : 1;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

// The render alone (PanoramaCamera), grey against grey + colour, at a fixed view.
void panoramaRender(benchmark::State& state, bool colour) {
  try {
    const PanoramaCamera camera(std::make_shared<const Panorama>(
                                    Panorama::load(std::string(VANTAGE_DATA_DIR) + "/city.exr")),
                                CameraIntrinsics::paperCamera());
    const Mat3 R_VW = fromEuler(2, 5, 30);
    cv::Mat grey, bgr;
    camera.renderWithColour(R_VW, grey, bgr);  // builds the colour pyramid outside the timing
    for (auto _ : state) {
      if (colour)
        camera.renderWithColour(R_VW, grey, bgr);
      else
        camera.render(R_VW, grey);
      benchmark::DoNotOptimize(grey.data);
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

void BM_SimulatorStep_Grey(benchmark::State& state) { simulatorStep(state, false); }
void BM_SimulatorStep_Colour(benchmark::State& state) { simulatorStep(state, true); }

void BM_SimulatorRender_Grey(benchmark::State& state) { panoramaRender(state, false); }
void BM_SimulatorRender_Colour(benchmark::State& state) { panoramaRender(state, true); }

BENCHMARK(BM_SimulatorRender_Grey)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(200)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_SimulatorRender_Colour)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(200)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_SimulatorStep_Grey)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(200)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_SimulatorStep_Colour)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(200)
    ->Repetitions(10)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace vantage
