#pragma once
// Counts heap allocations in a test binary: linking tandem_test_allocation_probe replaces the
// global operator new, so a test can prove that a hot path allocates nothing, or that a
// malformed message is rejected without a large allocation.
#include <cstddef>

namespace tandem::testing {

/// Number of calls to operator new so far.
long allocation_count();
/// The largest single allocation since the last reset, in bytes.
std::size_t largest_allocation();
void reset_largest_allocation();

}  // namespace tandem::testing
