// tests/alloc/alloc_counter.hpp — counts heap allocations made by the calling thread while armed.
#pragma once
#include <cstddef>

namespace hc::test {

// Armed per thread: allocations on other threads (Modbus, console) are not counted here.
void arm_allocation_counter();
std::size_t disarm_allocation_counter();  // returns allocations since arm
// Every allocation and free in the process so far, on any thread (for a server thread the test
// cannot arm: take the difference over a stretch in which no other thread allocates).
std::size_t allocations_on_all_threads();

}  // namespace hc::test
