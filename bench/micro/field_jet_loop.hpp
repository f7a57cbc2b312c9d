#pragma once
// The timed loop shared by the field-map benchmarks: one evaluation to state.range(0)-th
// order per iteration, at a point that moves a little so no result can be reused.

#include <benchmark/benchmark.h>

#include "ferro/model/field_map.hpp"

namespace ferro::bench {

inline void evaluateFieldJets(benchmark::State& state, const FieldMap& map) {
  FieldJet jet;
  Vec2 p(0.01, -0.004);
  const int order = static_cast<int>(state.range(0));
  for (auto _ : state) {
    map.evaluate(p, order, jet);
    benchmark::DoNotOptimize(jet.b.data());
    p.x() += 1e-9;
  }
}

}  // namespace ferro::bench
