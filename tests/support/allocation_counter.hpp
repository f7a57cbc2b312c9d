#pragma once
// Counts heap allocations through operator new between start and stop, to check that a hot
// path (a controller step, the estimator, a field evaluation) allocates nothing after warm-up.
// Every test executable links the counting operator new (tests/support/allocation_counter.cpp).

namespace ferro::test_support {

void startCountingAllocations();
/// Stops counting; returns the allocations since the start.
long stopCountingAllocations();

}  // namespace ferro::test_support
