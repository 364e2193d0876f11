#pragma once
// Counts the program's heap allocations, for tests that show a hot path allocates nothing.
// Linking the `cosearch_test_allocation_counter` library replaces every form of the global
// operator new/delete with a counting malloc/free pair (see allocation_counter.cpp).
#include <cstdint>

namespace cosearch::test_support {

/// Allocations through any operator new since the program started (all threads).
std::uint64_t allocation_count();

}  // namespace cosearch::test_support
