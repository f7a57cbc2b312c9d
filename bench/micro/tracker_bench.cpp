// Per-frame cost of the tracker and of the simulated camera on the paper rig (design §9;
// target: tracker <= 1 ms per frame on one core). Run from a Release build:
//   build/bench/ferro_bench_micro --benchmark_filter='Tracker|SimCamera'

#include <cmath>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "ferro/app/scenario.hpp"
#include "ferro/estimation/tracker.hpp"
#include "ferro/sim/sim_camera.hpp"
#include "ferro/model/rig.hpp"

namespace {

using ferro::PlantState;
using ferro::Vec2;

constexpr int kFrames = 50;

/// The paper's 26.4 mm circle in tangential mode at sigma 2, one frame per cycle; with a ball
/// touching the droplet's front when `ball` is set.
PlantState scene(int frame, bool ball) {
  const double t = 0.02 * frame;
  const double phase = 0.4 * t;
  PlantState s;
  s.t_s = t;
  s.droplet_position = 0.0132 * Vec2(std::cos(phase), std::sin(phase));
  s.droplet_axis = Vec2(-std::sin(phase), std::cos(phase));
  s.droplet_sigma = 2.0;
  s.has_ball = ball;
  s.ball_position = s.droplet_position + (2.5e-3 * std::sqrt(2.0) + 1e-3) * s.droplet_axis;
  return s;
}

std::vector<cv::Mat> renderFrames(const ferro::Rig& rig, bool ball) {
  ferro::sim::SimCamera camera(rig);
  std::vector<cv::Mat> frames(kFrames);
  for (int i = 0; i < kFrames; ++i) camera.render(scene(i, ball), frames[static_cast<std::size_t>(i)]);
  return frames;
}

/// The tracker following the droplet (and the ball, argument 1) frame to frame.
void BM_TrackerPerFrame(benchmark::State& state) {
  cv::setNumThreads(1);
  const ferro::Rig rig = ferro::loadRig("paper");
  const std::vector<cv::Mat> frames = renderFrames(rig, state.range(0) != 0);
  ferro::estimation::Tracker tracker(rig);
  int i = 0;
  for (auto _ : state) {
    const auto& observation = tracker.track(frames[static_cast<std::size_t>(i % kFrames)], 0.02 * i);
    benchmark::DoNotOptimize(observation.droplet_position.data());
    ++i;
  }
}
BENCHMARK(BM_TrackerPerFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

/// The worst case: every frame searched in full, as after the droplet was lost.
void BM_TrackerFullFrameSearch(benchmark::State& state) {
  cv::setNumThreads(1);
  const ferro::Rig rig = ferro::loadRig("paper");
  const std::vector<cv::Mat> frames = renderFrames(rig, true);
  ferro::estimation::Tracker tracker(rig);
  int i = 0;
  for (auto _ : state) {
    tracker.reset();
    const auto& observation = tracker.track(frames[static_cast<std::size_t>(i % kFrames)], 0.02 * i);
    benchmark::DoNotOptimize(observation.droplet_position.data());
    ++i;
  }
}
BENCHMARK(BM_TrackerFullFrameSearch)->Unit(benchmark::kMicrosecond);

/// The paper's sort (scenarios/manip-sort-piles.yaml: eight objects of five colours) where it
/// starts, the droplet circling beside it: every object followed frame to frame (argument 0),
/// or every frame searched in full (1), as after the droplet and every object were lost.
void BM_TrackerCluttered(benchmark::State& state) {
  cv::setNumThreads(1);
  const ferro::app::Scenario scenario =
      ferro::app::loadScenario(std::string(FERRO_SCENARIO_DIR) + "/manip-sort-piles.yaml");
  ferro::sim::SimCamera camera(scenario.rig, ferro::sim::SimCameraSettings{}, scenario.scene);
  std::vector<cv::Mat> frames(kFrames);
  for (int i = 0; i < kFrames; ++i) {
    PlantState s = scene(i, false);
    for (const Vec2& at : scenario.initial_objects) s.objects[static_cast<std::size_t>(s.object_count++)].position = at;
    camera.render(s, frames[static_cast<std::size_t>(i)]);
  }
  ferro::estimation::Tracker tracker(scenario.rig, ferro::estimation::TrackerSettings{}, scenario.scene);
  for (std::size_t k = 0; k < scenario.initial_objects.size(); ++k)
    tracker.expectObjectAt(static_cast<int>(k), scenario.initial_objects[k]);
  int i = 0;
  for (auto _ : state) {
    if (state.range(0) != 0) tracker.reset();
    const auto& observation = tracker.track(frames[static_cast<std::size_t>(i % kFrames)], 0.02 * i);
    benchmark::DoNotOptimize(observation.objects.data());
    ++i;
  }
}
BENCHMARK(BM_TrackerCluttered)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_SimCameraRender(benchmark::State& state) {
  cv::setNumThreads(1);
  const ferro::Rig rig = ferro::loadRig("paper");
  ferro::sim::SimCamera camera(rig);
  cv::Mat frame;
  int i = 0;
  for (auto _ : state) {
    camera.render(scene(i++, state.range(0) != 0), frame);
    benchmark::DoNotOptimize(frame.data);
  }
}
BENCHMARK(BM_SimCameraRender)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
