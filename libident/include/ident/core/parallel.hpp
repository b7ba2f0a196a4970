#pragma once
// Parallel loops over independent items (samples, joints, logs) for the offline side: the log
// reader, the observers over a log, the fits. OpenMP (GCC's libgomp) behind one function, so that
// no other file needs OpenMP's flags; the runtime detector does not link this (docs/performance.md
// "Parallel evaluation").
//
// Determinism: parallel_for splits [0, n) into contiguous chunks of consecutive indices (a few
// per thread, handed out to threads as they come free) and calls body(begin, end) once per chunk;
// a body whose result for an index depends only on that index (not on the chunk it falls in), and
// that writes only the outputs of its own indices, gives bit-identical results for every thread
// count. Reductions across chunks are the caller's, in chunk order.

#include <cstddef>
#include <functional>

namespace ident {

/// Threads parallel_for may use: n >= 1, or 0 for every core (the default).
/// @throws std::invalid_argument for n < 0.
void set_thread_count(int n);

/// The threads parallel_for uses now (>= 1): the set count, or the cores when it is 0.
[[nodiscard]] int thread_count();

/// min_chunk for a loop over n items (joints) that should give each thread one chunk, so that a
/// body allocating a work buffer per chunk allocates one per thread: max(1, n / thread_count()).
[[nodiscard]] inline std::ptrdiff_t chunk_per_thread(std::ptrdiff_t n) {
  const std::ptrdiff_t per = n / thread_count();
  return per > 1 ? per : 1;
}

/// min_chunk for a loop over a log's samples whose body costs a few operations per joint and
/// sample: smaller chunks would cost more to hand out than they save.
inline constexpr std::ptrdiff_t kSampleChunk = 65536;

/// Calls body(begin, end) on contiguous chunks that cover [0, n) once, in parallel when
/// thread_count() > 1 and n >= 2 * min_chunk (chunks of at least min_chunk indices, at most 4 per
/// thread); with one thread or inside another parallel_for, once on [0, n). An exception thrown
/// by a body is rethrown after every chunk has finished; when several throw, the one of the
/// lowest chunk (the first in index order, as a serial loop would have thrown).
void parallel_for(std::ptrdiff_t n, const std::function<void(std::ptrdiff_t, std::ptrdiff_t)>& body,
                  std::ptrdiff_t min_chunk = 1);

}  // namespace ident
