// Two NMPCs solving on two threads at once, with the default LDL linear solver (MUMPS is not
// thread-safe): a tracking NMPC on a circle and a transport NMPC pushing a ball, each in closed
// loop with its own plant, give bit for bit what each gives alone. The LDL's per-solve state
// (its primal count) must stay with the solve's own thread: with one shared count, the
// transport's KKT systems would be ordered by the tracking's and the other way round. The
// virtual budget makes every run the same however the threads are scheduled.

#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/plant.hpp"
#include "ferro/mpc/nmpc.hpp"
#include "ferro/mpc/transport_nmpc.hpp"
#include "mpc/transport_loop.hpp"

namespace ferro::mpc {
namespace {

/// What a run commanded, cycle by cycle.
struct Trace {
  std::vector<Currents> currents;
  std::vector<int> iterations;
};

/// `cycles` of `controller` in closed loop with `plant`, seeing the plant's true state.
Trace run(control::Controller& controller, Plant& plant, int cycles) {
  Trace trace;
  for (int k = 0; k < cycles; ++k) {
    const PlantState& s = plant.state();
    const control::Command& c = controller.step(exactEstimate(s), s.t_s);
    trace.currents.push_back(c.currents);
    trace.iterations.push_back(c.iterations);
    plant.step(c.currents, plant.rig().cycle_s);
  }
  return trace;
}

struct Runs : testing::TransportSetup {
  static constexpr int kCycles = 120;

  Trace tracking() const {
    const std::shared_ptr<const control::Path> circle(control::makeCircle(Vec2::Zero(), 0.0132, 0.4, 0.0, 0.0));
    Nmpc nmpc(rig, map, control::Reference(circle, control::DeformationSpec{}), NmpcSettings{});
    PlantState initial;
    initial.droplet_position = circle->sample(0.0).position;
    Plant truth(rig, plant, initial);
    return run(nmpc, truth, kCycles);
  }

  Trace transport() const {
    const std::shared_ptr<const control::Path> line(control::makeLine(Vec2(0.0, 0.0), Vec2(6e-3, 0.0), 1.1e-3));
    TransportNmpc nmpc(rig, map, oneBallScene(rig), line, NmpcSettings{}, TransportSettings{});
    Plant truth = makePlant(Vec2(-5e-3, 4e-3), Vec2(0.0, 0.0));
    return run(nmpc, truth, kCycles);
  }
};

void expectSame(const Trace& alone, const Trace& together) {
  ASSERT_EQ(alone.currents.size(), together.currents.size());
  for (size_t k = 0; k < alone.currents.size(); ++k) {
    // Exact: the same arithmetic in the same order.
    EXPECT_TRUE((alone.currents[k].array() == together.currents[k].array()).all()) << "cycle " << k;
    EXPECT_EQ(alone.iterations[k], together.iterations[k]) << "cycle " << k;
  }
}

TEST(ConcurrentNmpc, ATrackingAndATransportNmpcOnTwoThreadsSolveAsEachDoesAlone) {
  const Runs runs;
  const Trace tracking_alone = runs.tracking();
  const Trace transport_alone = runs.transport();
  ASSERT_GT(transport_alone.iterations.back() + tracking_alone.iterations.back(), 0);

  Trace tracking_together, transport_together;
  std::thread tracking([&] { tracking_together = runs.tracking(); });
  std::thread transport([&] { transport_together = runs.transport(); });
  tracking.join();
  transport.join();
  expectSame(tracking_alone, tracking_together);
  expectSame(transport_alone, transport_together);
}

}  // namespace
}  // namespace ferro::mpc
