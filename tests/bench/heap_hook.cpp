#include "bench/heap_hook.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TRA_BENCH_HEAP_HOOK 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define TRA_BENCH_HEAP_HOOK 0
#endif
#endif
#if !defined(TRA_BENCH_HEAP_HOOK) && defined(__GLIBC__)
#define TRA_BENCH_HEAP_HOOK 1
#endif
#if !defined(TRA_BENCH_HEAP_HOOK)
#define TRA_BENCH_HEAP_HOOK 0
#endif

namespace {
std::atomic<long> g_calls{0}, g_live{0}, g_peak{0};

#if TRA_BENCH_HEAP_HOOK
void Added(long bytes) {
  g_calls.fetch_add(1, std::memory_order_relaxed);
  const long now = g_live.fetch_add(bytes, std::memory_order_relaxed) + bytes;
  long peak = g_peak.load(std::memory_order_relaxed);
  while (now > peak && !g_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
  }
}
void Removed(long bytes) {
  g_live.fetch_sub(bytes, std::memory_order_relaxed);
}
#endif
}  // namespace

namespace tra::bench::heap_hook {
bool Available() { return TRA_BENCH_HEAP_HOOK != 0; }
long Calls() { return g_calls.load(); }
long LiveBytes() { return g_live.load(); }
long PeakBytes() { return g_peak.load(); }
void ResetPeak() { g_peak.store(g_live.load()); }
}  // namespace tra::bench::heap_hook

#if TRA_BENCH_HEAP_HOOK
#include <malloc.h>

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);

static long Usable(void* p) { return static_cast<long>(malloc_usable_size(p)); }

void* malloc(size_t size) {
  void* p = __libc_malloc(size);
  if (p) Added(Usable(p));
  return p;
}

void* calloc(size_t n, size_t size) {
  void* p = __libc_calloc(n, size);
  if (p) Added(Usable(p));
  return p;
}

void* realloc(void* old, size_t size) {
  const long before = old ? Usable(old) : 0;
  void* p = __libc_realloc(old, size);
  if (p) {
    if (old) Removed(before);
    Added(Usable(p));
  } else if (old && size == 0) {
    Removed(before);  // realloc(p, 0) freed p
  }
  return p;
}

void free(void* p) {
  if (!p) return;
  Removed(Usable(p));
  __libc_free(p);
}

void* memalign(size_t alignment, size_t size) {
  void* p = __libc_memalign(alignment, size);
  if (p) Added(Usable(p));
  return p;
}

void* aligned_alloc(size_t alignment, size_t size) { return memalign(alignment, size); }

int posix_memalign(void** out, size_t alignment, size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif
