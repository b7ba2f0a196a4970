#pragma once
// Counts heap allocations made by this process while a scope is active, by interposing malloc,
// calloc, realloc, posix_memalign, aligned_alloc and operator new (glibc lets an executable
// replace them). Catches allocations made inside shared libraries (KDL, Eigen's aligned malloc).
// Under AddressSanitizer it counts through ASan's allocation hook instead (alloc_counter.cpp).
//
//   ident::test::AllocationCounter counter;   // starts counting
//   compute_dynamics(model, ws, q, dq);
//   REQUIRE(counter.count() == 0);

#include <cstddef>

namespace ident::test {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  [[nodiscard]] std::size_t count() const;
};

}  // namespace ident::test
