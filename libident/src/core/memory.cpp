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

namespace ident {

namespace {

constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;

// The first word of a one-line /proc or /sys file, "" when it cannot be read.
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

}  // namespace

void advise_huge_pages(const void* p, std::size_t bytes) {
#if defined(MADV_HUGEPAGE)
  if (bytes < (std::size_t{4} << 20)) return;
  const auto b = (reinterpret_cast<std::uintptr_t>(p) + kHugePage - 1) & ~(kHugePage - 1);
  const auto e = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHugePage - 1);
  if (e > b) (void)::madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

HeapTuning tune_heap_for_large_data(std::size_t reserve) {
  HeapTuning done;
#if defined(__GLIBC__) && !defined(IDENT_MALLOC_REPLACED)
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, -1);  // mallopt(3): never trim
  mallopt(M_ARENA_MAX, 1);
  done.keeps_freed_memory = true;

  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) {
    const auto quarter = static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) / 4;
    if (reserve > quarter) reserve = quarter;
  }
  // Address space is what the reservation takes: under a limit on it (ulimit -v), at most a
  // quarter of the limit, so that the file mappings and everything else still fit.
  rlimit as{};
  if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY && reserve > as.rlim_cur / 4)
    reserve = static_cast<std::size_t>(as.rlim_cur / 4);
  if (reserve < (std::size_t{8} << 20) || !huge_pages_available() ||
      first_line("/proc/sys/vm/overcommit_memory") == "2")
    return done;

  // The block must come from the heap (brk), not from a mapping of its own that free() unmaps:
  // mmap is switched off for this one allocation. free() merges it into the heap's top, where
  // later blocks are carved from; the advice stays with the address range.
  mallopt(M_MMAP_MAX, 0);
  void* block = std::malloc(reserve);
  mallopt(M_MMAP_MAX, 65536);  // glibc's default
  if (block == nullptr) return done;
  advise_huge_pages(block, reserve);
  std::free(block);
  done.huge_page_bytes = reserve;
#else
  (void)reserve;
#endif
  return done;
}

}  // namespace ident
