// parallel_for on OpenMP (header: the contract). Without OpenMP (a compiler that has no runtime
// for it) every loop runs serially, with the same chunks.

#include "ident/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#ifdef IDENT_HAVE_OPENMP
#include <omp.h>
#endif

namespace ident {
namespace {

std::atomic<int> g_threads{0};

int cores() {
#ifdef IDENT_HAVE_OPENMP
  return std::max(1, omp_get_num_procs());
#else
  return std::max(1u, std::thread::hardware_concurrency());
#endif
}

bool in_parallel() {
#ifdef IDENT_HAVE_OPENMP
  return omp_in_parallel() != 0;
#else
  return false;
#endif
}

}  // namespace

void set_thread_count(int n) {
  if (n < 0)
    throw std::invalid_argument("set_thread_count: n must be >= 0, got " + std::to_string(n));
  g_threads.store(n);
}

int thread_count() {
  const int n = g_threads.load();
  return n > 0 ? n : cores();
}

void parallel_for(std::ptrdiff_t n, const std::function<void(std::ptrdiff_t, std::ptrdiff_t)>& body,
                  std::ptrdiff_t min_chunk) {
  if (n <= 0) return;
  min_chunk = std::max<std::ptrdiff_t>(min_chunk, 1);
  const int threads = in_parallel() ? 1 : thread_count();
  // Up to kChunksPerThread chunks per thread, handed out as threads come free: on a machine
  // shared with other jobs a thread that loses its core holds up one small chunk, not half of
  // the loop. Which thread runs a chunk does not change what it computes.
  constexpr std::ptrdiff_t kChunksPerThread = 4;
  const std::ptrdiff_t chunks =
      threads <= 1 ? 1 : std::min<std::ptrdiff_t>(kChunksPerThread * threads, n / min_chunk);
  if (chunks <= 1) {
    body(0, n);
    return;
  }
  // Chunk c is [c n / chunks, (c + 1) n / chunks): a function of n and chunks only.
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(chunks));
  auto run = [&](std::ptrdiff_t c) {
    try {
      body(c * n / chunks, (c + 1) * n / chunks);
    } catch (...) {
      errors[static_cast<std::size_t>(c)] = std::current_exception();
    }
  };
#ifdef IDENT_HAVE_OPENMP
  const int team = std::min<int>(threads, static_cast<int>(chunks));
#pragma omp parallel for schedule(dynamic, 1) num_threads(team)
  for (std::ptrdiff_t c = 0; c < chunks; ++c) run(c);
#else
  for (std::ptrdiff_t c = 0; c < chunks; ++c) run(c);
#endif
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace ident
