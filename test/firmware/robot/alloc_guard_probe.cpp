// Links the allocation guard as locopush_robot does and shows it sees heap calls: prints the
// counts for a window in which the program makes exactly 3 C allocations (malloc, calloc,
// realloc) and 2 C++ ones, and frees 4 blocks, and for a disarmed window after it. Built at
// -O0 and with every pointer escaping, so no allocation is optimised away. Checked by CTest.
#include "firmware/robot/alloc_guard.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {
void escape(void* p) { asm volatile("" : : "r"(p) : "memory"); }
}  // namespace

int main() {
  using namespace locopush::robot;
  alloc_guard_arm(AllocGuardMode::Count);
  void* a = std::malloc(16);
  void* b = std::calloc(4, 8);
  b = std::realloc(b, 64);
  int* c = new int(3);
  std::vector<double>* v = new std::vector<double>();  // no elements: one allocation
  escape(a), escape(b), escape(c), escape(v);
  delete v;
  delete c;
  std::free(b);
  std::free(a);
  const AllocCounts armed = alloc_guard_counts();
  alloc_guard_disarm();
  void* d = std::malloc(8);
  escape(d);
  std::free(d);
  const AllocCounts after = alloc_guard_counts();
  std::printf("armed: %" PRIu64 " allocations %" PRIu64 " frees; disarmed: %" PRIu64 " allocations\n",
              armed.allocations, armed.frees, after.allocations - armed.allocations);
  return 0;
}
