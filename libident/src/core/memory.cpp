#include "ident/core/memory.hpp"

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__unix__)
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>
#endif

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define IDENT_MALLOC_REPLACED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define IDENT_MALLOC_REPLACED 1
#endif
#endif

#if defined(__GLIBC__) && !defined(IDENT_MALLOC_REPLACED)
#define IDENT_TUNE_GLIBC_HEAP 1
#endif

namespace ident {

#if defined(MADV_HUGEPAGE)
void advise_huge_pages(const void* p, std::size_t bytes) {
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;  // x86-64's; others: fewer pages
  if (bytes < (std::size_t{4} << 20)) return;
  const auto b = (reinterpret_cast<std::uintptr_t>(p) + kHugePage - 1) & ~(kHugePage - 1);
  const auto e = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHugePage - 1);
  if (e > b) (void)::madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
}
#else
void advise_huge_pages(const void* /*p*/, std::size_t /*bytes*/) {}
#endif

#if defined(IDENT_TUNE_GLIBC_HEAP)
namespace {

// The first line of a one-line /proc or /sys file, "" when it cannot be read.
std::string first_line(const char* path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

// Transparent huge pages can be had for an madvised range: the mode is "always" or "madvise"
// (the file reads "always [madvise] never", the selected one in brackets).
bool huge_pages_available() {
  const std::string mode = first_line("/sys/kernel/mm/transparent_hugepage/enabled");
  return mode.find("[always]") != std::string::npos || mode.find("[madvise]") != std::string::npos;
}

// At most a quarter of a resource limit, if there is one.
std::size_t within_limit(std::size_t bytes, int resource) {
  rlimit lim{};
  if (::getrlimit(resource, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && bytes > lim.rlim_cur / 4)
    return static_cast<std::size_t>(lim.rlim_cur / 4);
  return bytes;
}

// Grows the heap by `reserve` bytes of address space advised MADV_HUGEPAGE and gives it back to
// malloc; returns the bytes reserved (0 when the block did not come from the heap).
// The block must come from the heap (brk), not from a mapping of its own that free() unmaps:
// mmap is switched off for this one allocation (and set back to glibc's default, 65536).
// free() merges it into the heap's top, where later blocks are carved from; the advice stays
// with the address range. Whether it worked is checked, not assumed: another malloc (valgrind,
// a leak checker, a preloaded allocator) may have served the block from elsewhere.
std::size_t reserve_huge_page_heap(std::size_t reserve) {
  void* const top_before = ::sbrk(0);
  mallopt(M_MMAP_MAX, 0);
  void* block = std::malloc(reserve);
  mallopt(M_MMAP_MAX, 65536);
  void* const top_after = ::sbrk(0);
  if (block == nullptr) return 0;
  // From the heap: the break moved past the block's end (the block may begin in the old top
  // chunk, below the old break).
  const auto end = reinterpret_cast<std::uintptr_t>(block) + reserve;
  const bool from_heap = top_before != reinterpret_cast<void*>(-1) &&
                         end > reinterpret_cast<std::uintptr_t>(top_before) &&
                         end <= reinterpret_cast<std::uintptr_t>(top_after);
  if (from_heap) advise_huge_pages(block, reserve);
  std::free(block);
  return from_heap ? reserve : 0;
}

}  // namespace

HeapTuning tune_heap_for_large_data(std::size_t reserve) {
  HeapTuning done;
  // mallopt returns 1 on success (a 32 MB threshold is refused where glibc's maximum is lower).
  done.keeps_freed_memory = mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1 &&
                            mallopt(M_TRIM_THRESHOLD, -1) == 1;  // mallopt(3): -1, never trim
  mallopt(M_ARENA_MAX, 1);

  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) {
    const auto quarter = static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) / 4;
    if (reserve > quarter) reserve = quarter;
  }
  // The reservation takes address space and counts as data (brk): under a limit on either
  // (ulimit -v, ulimit -d), at most a quarter of it, so that the file mappings and everything
  // else still fit.
  reserve = within_limit(within_limit(reserve, RLIMIT_AS), RLIMIT_DATA);
  if (!done.keeps_freed_memory || reserve < (std::size_t{8} << 20) || !huge_pages_available() ||
      first_line("/proc/sys/vm/overcommit_memory") == "2")
    return done;

  done.huge_page_bytes = reserve_huge_page_heap(reserve);
  return done;
}

void release_free_memory() {
  // The trim also shrinks the heap's top, the untouched reservation with it (sbrk back). Reserving
  // it again was measured: the 10M-row fit's peak went 1.89 -> 2.03 GB (the envelope's blocks
  // then come from fresh huge pages rather than the trimmed holes), so it is not done.
  malloc_trim(0);
}
#else
HeapTuning tune_heap_for_large_data(std::size_t /*reserve*/) { return HeapTuning{}; }
void release_free_memory() {}
#endif

}  // namespace ident
