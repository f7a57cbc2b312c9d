// Field map and actuation evaluations: the NMPC's inner loop evaluates them at every interval.

#include <benchmark/benchmark.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "field_jet_loop.hpp"

namespace {

using namespace ferro;

void BM_MonopoleFieldJet(benchmark::State& state) {
  const Rig rig = loadRig("paper");
  bench::evaluateFieldJets(state, MonopoleFieldMap::fromRig(rig));
}
BENCHMARK(BM_MonopoleFieldJet)->DenseRange(0, 3);

void BM_Actuation(benchmark::State& state) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  const Actuation actuation(map, rig.droplet.forceCoefficient());
  ActuationData data;
  Currents c;
  c << 1.0, -0.5, 2.0, 0.3, -1.2;
  Vec2 p(0.01, -0.004);
  const int order = static_cast<int>(state.range(0));
  for (auto _ : state) {
    actuation.evaluate(p, c, order, data);
    benchmark::DoNotOptimize(data.force.data());
    p.x() += 1e-9;
  }
}
BENCHMARK(BM_Actuation)->DenseRange(0, 2);

}  // namespace
