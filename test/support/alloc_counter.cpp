#include "alloc_counter.hpp"

#include <atomic>
#include <cstdlib>

extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t size);
void __real_free(void* p);
int __real_posix_memalign(void** p, std::size_t align, std::size_t size);
void* __real_aligned_alloc(std::size_t align, std::size_t size);
void* __real_memalign(std::size_t align, std::size_t size);
}

namespace {

std::atomic<bool> g_open{false};
std::atomic<bool> g_live{false};
std::atomic<std::size_t> g_mallocs{0};
std::atomic<std::size_t> g_callocs{0};
std::atomic<std::size_t> g_reallocs{0};
std::atomic<std::size_t> g_frees{0};

inline void count(std::atomic<std::size_t>& counter) {
  g_live.store(true, std::memory_order_relaxed);
  if (g_open.load(std::memory_order_relaxed)) {
    counter.fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace

extern "C" {

void* __wrap_malloc(std::size_t size) {
  count(g_mallocs);
  return __real_malloc(size);
}

void* __wrap_calloc(std::size_t n, std::size_t size) {
  count(g_callocs);
  return __real_calloc(n, size);
}

void* __wrap_realloc(void* p, std::size_t size) {
  count(g_reallocs);
  return __real_realloc(p, size);
}

void __wrap_free(void* p) {
  if (p != nullptr) count(g_frees);
  __real_free(p);
}

int __wrap_posix_memalign(void** p, std::size_t align, std::size_t size) {
  count(g_mallocs);
  return __real_posix_memalign(p, align, size);
}

void* __wrap_aligned_alloc(std::size_t align, std::size_t size) {
  count(g_mallocs);
  return __real_aligned_alloc(align, size);
}

void* __wrap_memalign(std::size_t align, std::size_t size) {
  count(g_mallocs);
  return __real_memalign(align, size);
}

}  // extern "C"

namespace locopush::testing {

HeapWindow::HeapWindow() {
  g_mallocs = 0;
  g_callocs = 0;
  g_reallocs = 0;
  g_frees = 0;
  g_open.store(true);
}

HeapWindow::~HeapWindow() { g_open.store(false); }

HeapCounts HeapWindow::counts() const {
  HeapCounts c;
  c.mallocs = g_mallocs.load();
  c.callocs = g_callocs.load();
  c.reallocs = g_reallocs.load();
  c.frees = g_frees.load();
  return c;
}

bool heap_counter_is_live() {
  // One call through the wrapper proves the link-time wrapping is in place.
  void* p = std::malloc(1);
  std::free(p);
  return g_live.load();
}

}  // namespace locopush::testing
