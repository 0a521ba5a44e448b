// tests/alloc/alloc_counter.hpp — counts heap allocations made by the calling thread while armed.
#pragma once
#include <cstddef>

namespace hc::test {

// Armed per thread: allocations on other threads (Modbus, console) are not counted here.
void arm_allocation_counter();
std::size_t disarm_allocation_counter();  // returns allocations since arm

}  // namespace hc::test
