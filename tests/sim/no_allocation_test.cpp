// The tracker and the simulated camera allocate nothing per frame after the first, nor does a
// whole cycle of the rig loop on the simulated rig. OpenCV allocates through malloc and
// posix_memalign, not operator new, so every C allocation is counted while armed: through the
// sanitizer's allocation hook under AddressSanitizer (which owns malloc, and whose start-up
// a replaced malloc crashes), else by interposing the C allocator itself.

#include <atomic>
#include <cstddef>
#include <cmath>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "ferro/estimation/estimator.hpp"
#include "ferro/estimation/tracker.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/sim/sim_camera.hpp"
#include "ferro/sim/sim_rig.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/mpc/pid_baseline.hpp"
#include "ferro/mpc/pid_transport.hpp"
#include "ferro/control/reference.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define FERRO_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FERRO_ASAN 1
#endif
#endif

namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
void count() {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#ifdef FERRO_ASAN
// The sanitizer runtime's hook (sanitizer/allocator_interface.h, which GCC does not install).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void countMalloc(const volatile void*, std::size_t) { count(); }
void ignoreFree(const volatile void*) {}
// Installed before main, ahead of any allocation a test could make.
[[maybe_unused]] const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(countMalloc, ignoreFree);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
}
#endif

namespace ferro::sim {
namespace {

TEST(NoAllocationTest, TheCountSeesACAllocation) {
  // Without this the tests below would pass if the counting itself had stopped working.
  g_allocations = 0;
  g_count_allocations = true;
  void* volatile p = std::malloc(24);
  g_count_allocations = false;
  std::free(p);
  EXPECT_GE(g_allocations.load(), 1);
}

/// The paper rig, and the same camera turned and seen through a lens: the tracker undoes the
/// lens point by point, never on whole frames, and allocates nothing doing so.
class TrackerAllocationTest : public ::testing::TestWithParam<bool> {};

TEST_P(TrackerAllocationTest, TrackerAndSimCameraAllocateNothingAfterTheFirstFrame) {
  Rig rig = loadRig("paper");
  if (GetParam()) {
    rig.camera.rotation_rad = 0.3;
    rig.camera.lens.focal_px = Vec2(820.0, 819.5);
    rig.camera.lens.principal_px = Vec2(259.0, 189.5);
    rig.camera.lens.distortion = {-0.21, 0.12, 6e-4, -4e-4, 0.0};
  }
  SimCamera camera(rig);
  estimation::Tracker tracker(rig);
  cv::Mat frame;
  PlantState s;
  s.droplet_sigma = 2.0;
  s.has_ball = true;
  const auto move = [&](int k) {
    s.t_s = 0.02 * k;
    s.droplet_position = Vec2(1e-4 * k, -5e-5 * k);
    s.ball_position = s.droplet_position + Vec2(0.0, 4.5e-3);
  };
  move(0);
  camera.render(s, frame);
  tracker.track(frame, s.t_s);
  g_allocations = 0;
  g_count_allocations = true;
  for (int k = 1; k < 20; ++k) {
    move(k);
    camera.render(s, frame);
    tracker.track(frame, s.t_s);
    // The full-frame search too.
    if (k == 10) tracker.reset();
  }
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_FALSE(tracker.track(frame, s.t_s).lost);
}

INSTANTIATE_TEST_SUITE_P(Cameras, TrackerAllocationTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& param_info) {
                           return param_info.param ? "TurnedWithALens" : "Paper";
                         });

/// Counts allocations from the end of cycle `from` to the end of cycle `to`.
class ArmingObserver final : public hardware::CycleObserver {
 public:
  ArmingObserver(long from, long to) : from_(from), to_(to) {}
  void onCycle(const hardware::CycleReport& report) override {
    if (report.cycle == from_) {
      g_allocations = 0;
      g_count_allocations = true;
    }
    if (report.cycle == to_) g_count_allocations = false;
    stopped_ = report.stop != hardware::StopReason::kNone;
  }
  bool stopped() const { return stopped_; }

 private:
  long from_;
  long to_;
  bool stopped_ = false;
};

class NoAllocationOnEitherCamera : public ::testing::TestWithParam<bool> {};

TEST_P(NoAllocationOnEitherCamera, ACycleOfTheRigLoopOnTheSimulatedRigAllocatesNothing) {
  const Rig rig = loadRig("paper");
  PlantState initial;
  initial.droplet_position = Vec2(0.0132, 0.0);
  // The ideal renderer and plant, or the paper profile's (motion blur, highlight, shot noise, pinning).
  const bool paper = GetParam();
  SimRigSettings sim_settings;
  if (paper) sim_settings.camera_settings = paperCameraSettings();
  SimRig sim(rig, paper ? paperPlantSettings() : PlantSettings{}, initial, sim_settings);
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  estimation::Estimator estimator(rig, map);
  const control::Reference reference(control::makeCircle(Vec2::Zero(), 0.0132, 0.2, 0.0, 0.0),
                                     control::DeformationSpec{});
  mpc::PidBaseline pid(rig, map, reference, mpc::paperPidSettings(rig));
  hardware::RigLoopSettings settings;
  settings.observation_delay_cycles = 1;
  hardware::RigLoop loop(rig, hardware::RigParts{sim, sim.source(), sim.driver(), &sim.state()}, estimator, pid,
                         settings);
  ArmingObserver observer(3, 40);
  const hardware::RigLoopResult result = loop.run(41, observer, nullptr);
  g_count_allocations = false;
  EXPECT_EQ(result.reason, hardware::StopReason::kCompleted) << result.message;
  EXPECT_FALSE(observer.stopped());
  EXPECT_EQ(g_allocations.load(), 0);
}

INSTANTIATE_TEST_SUITE_P(IdealAndPaper, NoAllocationOnEitherCamera, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& param_info) {
                           return param_info.param ? "paper" : "ideal";
                         });

/// Ten objects of every colour and both shapes, a wall and a post, the droplet among them.
Scene crowdedScene(const Rig& rig, PlantState& initial) {
  Scene scene;
  const ObjectColour colours[] = {ObjectColour::kRed, ObjectColour::kGreen, ObjectColour::kBlue, ObjectColour::kYellow,
                                  ObjectColour::kWhite};
  for (int i = 0; i < kMaxObjects; ++i) {
    SceneObject object =
        sizedObject(rig, i % 2 == 0 ? ObjectShape::kBall : ObjectShape::kDisc, 1.5e-3 + 0.25e-3 * (i % 4));
    object.id = "o" + std::to_string(i);
    object.colour = colours[i % 5];
    scene.objects.push_back(object);
    const double angle = 2.0 * M_PI * i / kMaxObjects;
    initial.objects[static_cast<std::size_t>(i)].position = 0.02 * Vec2(std::cos(angle), std::sin(angle));
  }
  initial.object_count = kMaxObjects;
  Obstacle wall;
  wall.kind = Obstacle::Kind::kWall;
  wall.from = Vec2(-5e-3, -8e-3);
  wall.to = Vec2(5e-3, -8e-3);
  wall.radius_m = 0.5e-3;
  Obstacle post;
  post.from = post.to = Vec2(0.0, 9e-3);
  post.radius_m = 1.5e-3;
  scene.obstacles = {wall, post};
  return scene;
}

TEST(NoAllocationTest, ACycleWithTenObjectsAndObstaclesAllocatesNothing) {
  const Rig rig = loadRig("paper");
  PlantState initial;
  initial.droplet_position = Vec2(0.0132, 0.0);
  const Scene scene = crowdedScene(rig, initial);
  SimRig sim(rig, PlantSettings{}, initial, SimRigSettings{}, scene);
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  estimation::Estimator estimator(rig, map);
  const control::Reference reference(control::makeCircle(Vec2::Zero(), 0.0132, 0.2, 0.0, 0.0),
                                     control::DeformationSpec{});
  mpc::PidBaseline pid(rig, map, reference, mpc::paperPidSettings(rig));
  hardware::RigLoopSettings settings;
  settings.observation_delay_cycles = 1;
  hardware::RigLoop loop(rig, hardware::RigParts{sim, sim.source(), sim.driver(), &sim.state()}, estimator, pid,
                         settings);
  ArmingObserver observer(3, 40);
  const hardware::RigLoopResult result = loop.run(41, observer, nullptr);
  g_count_allocations = false;
  EXPECT_EQ(result.reason, hardware::StopReason::kCompleted) << result.message;
  EXPECT_EQ(g_allocations.load(), 0);
  // The loop did see them all.
  const Estimate& e = estimator.estimate(sim.now());
  ASSERT_EQ(e.object_count, kMaxObjects);
  for (int i = 0; i < kMaxObjects; ++i) {
    EXPECT_TRUE(e.objects[static_cast<std::size_t>(i)].tracked) << i;
    EXPECT_LT(
        (e.objects[static_cast<std::size_t>(i)].position - sim.state().objects[static_cast<std::size_t>(i)].position)
            .norm(),
        0.1e-3)
        << i;
  }
}

TEST(NoAllocationTest, AManyObjectTransportAllocatesNothingPerCycle) {
  // The PID's transport state machine (the NMPC's solver, Ipopt, allocates inside every solve:
  // docs/nmpc.md) pushing object 3 of the ten, after a startPush, with the camera in the loop.
  const Rig rig = loadRig("paper");
  PlantState initial;
  const Scene scene = crowdedScene(rig, initial);
  const Vec2 pushed = initial.objects[3].position;
  initial.droplet_position = pushed * 0.7;
  SimRig sim(rig, PlantSettings{}, initial, SimRigSettings{}, scene);
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  estimation::Estimator estimator(rig, map);
  const std::shared_ptr<const control::Path> first(control::makeLine(Vec2::Zero(), Vec2(5e-3, 0.0), 1.1e-3));
  mpc::PidTransport transport(rig, map, scene, first, mpc::paperPidSettings(rig), mpc::TransportSettings{});
  const std::shared_ptr<const control::Path> line(control::makeLine(pushed, pushed * 0.5, 1.1e-3));
  transport.startPush(line, 3, mpc::TransportSettings{}.approach.done_tolerance_m);
  hardware::RigLoopSettings settings;
  settings.observation_delay_cycles = 1;
  hardware::RigLoop loop(rig, hardware::RigParts{sim, sim.source(), sim.driver(), &sim.state()}, estimator, transport,
                         settings);
  ArmingObserver observer(3, 40);
  const hardware::RigLoopResult result = loop.run(41, observer, nullptr);
  g_count_allocations = false;
  EXPECT_EQ(result.reason, hardware::StopReason::kCompleted) << result.message;
  EXPECT_EQ(g_allocations.load(), 0);
  // It was pushing object 3 all along.
  EXPECT_EQ(transport.task().object(), 3);
  EXPECT_NE(transport.state(), mpc::PidTransport::State::kDone);
  EXPECT_GT((sim.state().droplet_position - initial.droplet_position).norm(), 0.2e-3);
}

}  // namespace
}  // namespace ferro::sim
