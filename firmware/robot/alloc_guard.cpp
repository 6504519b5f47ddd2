// The wrappers behind alloc_guard.hpp. Each __wrap_X is what the program's references to X
// resolve to; __real_X is the original. C++'s global allocation functions appear under their
// Itanium-ABI names (_Znwm: the one taking a size, _Znam: the array form, ...). std::size_t
// is unsigned long ("m") on both targets. The wrappers have C linkage, so only their names
// matter to the linker: the nothrow tag is passed as a pointer and the alignment as a size_t,
// which is how the ABI passes std::nothrow_t const& and std::align_val_t.
#include "firmware/robot/alloc_guard.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>

#include <unistd.h>

namespace locopush::robot {
namespace {

std::atomic<int> g_mode{-1};  ///< -1 disarmed, else an AllocGuardMode
std::atomic<std::uint64_t> g_allocations{0};
std::atomic<std::uint64_t> g_frees{0};

void on_allocation() {
  const int mode = g_mode.load(std::memory_order_relaxed);
  if (mode < 0) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (mode == static_cast<int>(AllocGuardMode::Abort)) {
    static const char kMessage[] = "locopush: heap allocation after the loop started (alloc_guard = abort)\n";
    const ssize_t ignored = write(2, kMessage, sizeof(kMessage) - 1);
    (void)ignored;
    std::abort();
  }
}

void on_free(const void* p) {
  if (p != nullptr && g_mode.load(std::memory_order_relaxed) >= 0) g_frees.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

const char* to_string(AllocGuardMode m) {
  switch (m) {
    case AllocGuardMode::Count: return "count";
    case AllocGuardMode::Abort: return "abort";
  }
  return "unknown";
}

void alloc_guard_arm(AllocGuardMode mode) {
  g_allocations = 0;
  g_frees = 0;
  g_mode.store(static_cast<int>(mode));
}

void alloc_guard_disarm() { g_mode.store(-1); }

bool alloc_guard_armed() { return g_mode.load() >= 0; }

AllocCounts alloc_guard_counts() {
  AllocCounts c;
  c.allocations = g_allocations.load();
  c.frees = g_frees.load();
  return c;
}

}  // namespace locopush::robot

using locopush::robot::on_allocation;
using locopush::robot::on_free;
using std::size_t;

extern "C" {
void* __real_malloc(size_t size);
void* __real_calloc(size_t n, size_t size);
void* __real_realloc(void* p, size_t size);
void __real_free(void* p);
int __real_posix_memalign(void** p, size_t align, size_t size);
void* __real_aligned_alloc(size_t align, size_t size);
void* __real_memalign(size_t align, size_t size);
void* __real__Znwm(size_t size);
void* __real__Znam(size_t size);
void* __real__ZnwmRKSt9nothrow_t(size_t size, const void* tag);
void* __real__ZnamRKSt9nothrow_t(size_t size, const void* tag);
void* __real__ZnwmSt11align_val_t(size_t size, size_t align);
void* __real__ZnamSt11align_val_t(size_t size, size_t align);
void __real__ZdlPv(void* p);
void __real__ZdaPv(void* p);
void __real__ZdlPvm(void* p, size_t size);
void __real__ZdaPvm(void* p, size_t size);
void __real__ZdlPvSt11align_val_t(void* p, size_t align);
void __real__ZdaPvSt11align_val_t(void* p, size_t align);

void* __wrap_malloc(size_t size) { return on_allocation(), __real_malloc(size); }
void* __wrap_calloc(size_t n, size_t size) { return on_allocation(), __real_calloc(n, size); }
void* __wrap_realloc(void* p, size_t size) { return on_allocation(), __real_realloc(p, size); }
void __wrap_free(void* p) { on_free(p), __real_free(p); }
int __wrap_posix_memalign(void** p, size_t align, size_t size) {
  return on_allocation(), __real_posix_memalign(p, align, size);
}
void* __wrap_aligned_alloc(size_t align, size_t size) { return on_allocation(), __real_aligned_alloc(align, size); }
void* __wrap_memalign(size_t align, size_t size) { return on_allocation(), __real_memalign(align, size); }

void* __wrap__Znwm(size_t size) { return on_allocation(), __real__Znwm(size); }
void* __wrap__Znam(size_t size) { return on_allocation(), __real__Znam(size); }
void* __wrap__ZnwmRKSt9nothrow_t(size_t size, const void* tag) {
  return on_allocation(), __real__ZnwmRKSt9nothrow_t(size, tag);
}
void* __wrap__ZnamRKSt9nothrow_t(size_t size, const void* tag) {
  return on_allocation(), __real__ZnamRKSt9nothrow_t(size, tag);
}
void* __wrap__ZnwmSt11align_val_t(size_t size, size_t align) {
  return on_allocation(), __real__ZnwmSt11align_val_t(size, align);
}
void* __wrap__ZnamSt11align_val_t(size_t size, size_t align) {
  return on_allocation(), __real__ZnamSt11align_val_t(size, align);
}
void __wrap__ZdlPv(void* p) { on_free(p), __real__ZdlPv(p); }
void __wrap__ZdaPv(void* p) { on_free(p), __real__ZdaPv(p); }
void __wrap__ZdlPvm(void* p, size_t size) { on_free(p), __real__ZdlPvm(p, size); }
void __wrap__ZdaPvm(void* p, size_t size) { on_free(p), __real__ZdaPvm(p, size); }
void __wrap__ZdlPvSt11align_val_t(void* p, size_t align) { on_free(p), __real__ZdlPvSt11align_val_t(p, align); }
void __wrap__ZdaPvSt11align_val_t(void* p, size_t align) { on_free(p), __real__ZdaPvSt11align_val_t(p, align); }
}  // extern "C"
