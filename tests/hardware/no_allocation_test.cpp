// The tracker and the simulated camera allocate nothing per frame after the first. OpenCV
// allocates through malloc and posix_memalign, not operator new, so this test binary
// interposes the C allocator itself and counts calls while armed.

#include <atomic>
#include <cstddef>

#include <gtest/gtest.h>

#include "ferro/estimation/tracker.hpp"
#include "ferro/hardware/sim_camera.hpp"
#include "ferro/model/rig.hpp"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
void count() {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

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

namespace ferro::hardware {
namespace {

TEST(NoAllocationTest, TrackerAndSimCameraAllocateNothingAfterTheFirstFrame) {
  const Rig rig = loadRig("paper");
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

}  // namespace
}  // namespace ferro::hardware
