#pragma once
// The process's heap policy for the offline commands (docs/performance.md "Memory the stages
// reuse, in huge pages"). The fits allocate one n x N matrix per stage and log, tens to hundreds
// of MB each, and touch every byte once; what that costs is the kernel's first-touch page faults,
// not the arithmetic (a third of the CPU time of `ident friction` on a 600k-row log, measured on
// a virtual machine where a 4 KiB fault costs ~7 us). Not for the runtime detector, which
// allocates nothing per cycle.

#include <cstddef>
#include <cstdint>

namespace ident {

/// What tune_heap_for_large_data() did, for the record (docs and tests).
struct HeapTuning {
  bool keeps_freed_memory = false;  ///< glibc: blocks up to 32 MB from one heap, kept when freed
  std::size_t huge_page_bytes = 0;  ///< heap range advised for transparent huge pages (0: none)
};

/// Call once at the start of a process, before large allocations and before any thread has
/// allocated (threads that did keep their own arenas, outside the reservation):
/// 1. blocks up to 32 MB (glibc's maximum mmap threshold) come from the heap and freed memory is
///    kept there (malloc never trims the heap; release_free_memory() does, on request), so a stage
///    reuses the pages the previous one freed instead of faulting fresh ones in; worker threads
///    allocate from the same heap (one arena: the parallel loops allocate per chunk, not per item,
///    so they do not wait on its lock), so what one thread frees another reuses;
/// 2. the heap is grown once by `reserve` bytes of address space (not memory: nothing is
///    touched, the RSS does not change) advised MADV_HUGEPAGE, and given back to malloc, so the
///    first touch of that range maps 2 MiB pages: 512 times fewer faults. Blocks of any size are
///    carved from it while they fit in what is left of it; beyond, glibc maps them on their own
///    as before. At most a quarter of the physical memory, of the address-space limit (ulimit -v)
///    and of the data limit (ulimit -d), if any. Skipped when the kernel's transparent huge pages
///    are "never", under strict overcommit (the range would be charged as committed memory), and
///    when the block did not come from the heap (another allocator serving malloc).
/// Results do not depend on it; it is a no-op on other C libraries and under sanitizers that
/// replace malloc. With the kernel's THP defrag setting "madvise" (its default), a first touch
/// in the range may compact memory first, which on a host with fragmented memory can take longer
/// than 4 KiB faults would.
HeapTuning tune_heap_for_large_data(std::size_t reserve = SIZE_MAX);

/// Gives the heap's free memory back to the kernel (glibc's malloc_trim: the free blocks inside
/// the heap too, not only its top), so that a stage's freed working memory does not stay
/// resident while the next stage works in other addresses. Between the stages of a long run on a
/// large log: the next stage's first touches fault again. The trim gives back the heap's top,
/// the untouched huge-page reservation with it: blocks carved beyond the heap's end afterwards,
/// and blocks over 32 MB that no free space holds (mapped on their own), fault in 4 KiB pages.
/// A no-op on other C libraries.
void release_free_memory();

/// Advises [p, p + bytes) for transparent huge pages before its first touch (whole 2 MiB pages
/// inside it only); blocks under 4 MiB are left alone. For large buffers a caller allocates
/// itself (the log reader's matrices); errors are ignored (it is advice).
void advise_huge_pages(const void* p, std::size_t bytes);

}  // namespace ident
