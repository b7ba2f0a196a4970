// tune_heap_for_large_data: the heap range it reserves is advised for huge pages (the kernel's own
// record of the advice, /proc/self/smaps), and a large block allocated after it lies inside that
// range (so it is not a fresh mapping of its own that free() would unmap).

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "ident/core/memory.hpp"

namespace {

struct Vma {
  std::uintptr_t begin = 0, end = 0;
  std::string flags;  // smaps' VmFlags line
};

// The mapping of /proc/self/smaps that contains `p` (begin == end == 0 when none does).
Vma vma_of(const void* p) {
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  std::ifstream in("/proc/self/smaps");
  std::string line;
  Vma cur, found;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("VmFlags:", 0) == 0) {
      if (inside) found.flags = line;
      continue;
    }
    const auto dash = line.find('-');
    const auto space = line.find(' ');
    if (dash != std::string::npos && space != std::string::npos && dash < space &&
        line.find_first_not_of("0123456789abcdef") == dash) {
      cur.begin = std::stoull(line.substr(0, dash), nullptr, 16);
      cur.end = std::stoull(line.substr(dash + 1, space - dash - 1), nullptr, 16);
      inside = a >= cur.begin && a < cur.end;
      if (inside) found = cur;
    }
  }
  return found;
}

}  // namespace

TEST_CASE(
    "tune_heap_for_large_data: a large block afterwards lies in a range advised for huge pages",
    "[core][memory]") {
  const ident::HeapTuning done = ident::tune_heap_for_large_data(std::size_t{256} << 20);
  if (!std::ifstream("/proc/self/smaps")) {
    WARN("skipped: no /proc/self/smaps");
    return;
  }
  if (done.huge_page_bytes == 0) {
    WARN(
        "skipped: no heap reservation here (another C library or allocator, a sanitizer's malloc, "
        "transparent huge pages off, or strict overcommit)");
    return;
  }
  CHECK(done.keeps_freed_memory);
  CHECK(done.huge_page_bytes == std::size_t{256} << 20);
  // 64 MB: above glibc's largest mmap threshold, so without the reservation it would be a
  // mapping of its own, without the advice.
  const std::size_t bytes = std::size_t{64} << 20;
  void* block = std::malloc(bytes);
  REQUIRE(block != nullptr);
  const Vma vma = vma_of(static_cast<char*>(block) + bytes / 2);
  CAPTURE(vma.flags);
  REQUIRE(vma.end > vma.begin);
  CHECK(vma.flags.find(" hg") != std::string::npos);  // MADV_HUGEPAGE
  std::free(block);
}
