// The rig loop on the simulated rig: the camera's view is the simulated camera's, so a droplet
// outside it is lost and stops the loop with the coils at zero.

#include <gtest/gtest.h>

#include "ferro/control/controller.hpp"
#include "ferro/estimation/estimator.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/sim/sim_rig.hpp"

namespace ferro::sim {
namespace {

using hardware::CycleReport;
using hardware::RigLoop;
using hardware::RigLoopResult;
using hardware::RigParts;
using hardware::StopReason;

class NudgeController final : public control::Controller {
 public:
  const control::Command& step(const Estimate&, double) override { return command_; }
  void reset() override {}
  std::string name() const override { return "nudge"; }

 private:
  control::Command command_;
};

class LastCycle final : public hardware::CycleObserver {
 public:
  void onCycle(const CycleReport& r) override { cycle = r.cycle; }
  long cycle = -1;
};

TEST(SimRigLoopTest, ADropletOutOfTheCamerasViewStopsTheSimulatedRig) {
  const Rig rig = loadRig("paper");
  PlantState initial;
  initial.droplet_position = Vec2(0.031, 0.0);  // inside the dish, outside the 56 mm wide view
  SimRig sim(rig, PlantSettings{}, initial, SimRigSettings{});
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  estimation::Estimator estimator(rig, map);
  NudgeController controller;
  RigLoop loop(rig, RigParts{sim, sim.source(), sim.driver(), &sim.state()}, estimator, controller);
  LastCycle last;
  const RigLoopResult r = loop.run(200, last, nullptr);
  EXPECT_EQ(r.reason, StopReason::kDropletLost);
  // Lost from the first frame; 0.5 s later the loop stops.
  EXPECT_EQ(last.cycle, 25);
  EXPECT_TRUE(sim.driver().safe());
  EXPECT_EQ(static_cast<SimCoilDriver&>(sim.driver()).held(), Currents::Zero());
}

}  // namespace
}  // namespace ferro::sim
