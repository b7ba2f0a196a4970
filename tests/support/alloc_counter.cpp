#include "alloc_counter.hpp"

// Under AddressSanitizer, malloc belongs to ASan: replacing it would bypass ASan's allocator (a
// block that one of ASan's interceptors, e.g. strdup or getline, allocated and our free released
// would crash), and a replaced operator new would hide exactly the heap errors ASan is there to
// find. There the count comes from ASan's allocation hook instead
// (__sanitizer_install_malloc_and_free_hooks: compiler-rt's <sanitizer/allocator_interface.h>;
// GCC's libasan exports it too, without the header), which sees every malloc, calloc, realloc,
// aligned allocation and operator new of the process. So the counting tests keep running, and
// checking, in the sanitizer build (scripts/sanitize). The hook lives in this object file with
// AllocationCounter, so it is linked and installed exactly when a test uses the counter. UBSan
// alone does not own malloc: a -fsanitize=undefined build keeps the interposer below.
// GCC says ASan is on with __SANITIZE_ADDRESS__, clang with __has_feature (clang 14 does not
// define the GCC macro).
#if defined(__SANITIZE_ADDRESS__)
#define IDENT_ALLOC_COUNTER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IDENT_ALLOC_COUNTER_ASAN 1
#endif
#endif

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::size_t> g_count{0};
inline void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#ifdef IDENT_ALLOC_COUNTER_ASAN
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*)(const volatile void*,
                                                                  std::size_t),
                                                         void (*)(const volatile void*));
namespace {
void on_malloc(const volatile void*, std::size_t) { note(); }
void on_free(const volatile void*) {}
[[maybe_unused]] const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  note();
  void* p = __libc_memalign(align, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  note();
  return __libc_memalign(align, n);
}
}

void* operator new(std::size_t n) {
  note();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  note();
  if (void* p = __libc_memalign(static_cast<std::size_t>(a), n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
#endif  // IDENT_ALLOC_COUNTER_ASAN

namespace ident::test {
AllocationCounter::AllocationCounter() {
  g_count.store(0);
  g_counting.store(true);
}
AllocationCounter::~AllocationCounter() { g_counting.store(false); }
std::size_t AllocationCounter::count() const { return g_count.load(); }
}  // namespace ident::test
