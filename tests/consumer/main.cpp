// Loads the built-in paper rig through an installed Ferro and evaluates the force on a droplet
// 5 mm from the centre towards coil 1, with only coil 1 driven: the force must point at coil 1.

#include <cmath>
#include <cstdio>

#include "ferro/model/actuation.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

int main() {
  const ferro::Rig rig = ferro::loadRig("paper");
  const ferro::MonopoleFieldMap map = ferro::MonopoleFieldMap::fromRig(rig);
  const ferro::Actuation actuation(map, rig.droplet.forceCoefficient());
  ferro::ActuationData data;
  ferro::Currents currents = ferro::Currents::Zero();
  currents(0) = 1.0;
  actuation.evaluate(ferro::Vec2(5e-3, 0.0), currents, 0, data);
  std::printf("rig %s: |B| %.3f mT, force (%.3e, %.3e) N with coil 1 at 1 A, 5 mm towards it\n", rig.name.c_str(),
              data.b.norm() * 1e3, data.force.x(), data.force.y());
  const bool towards_coil = data.force.x() > 0.0 && std::abs(data.force.y()) < 1e-3 * data.force.x();
  return towards_coil ? 0 : 1;
}
