// Counts heap calls (malloc, calloc, realloc, free and the aligned variants) inside a window.
//
// Works by link-time wrapping: every executable that links locopush_alloc_counter is linked
// with -Wl,--wrap=malloc,... so each call to those functions from a statically linked
// object (the program, the firmware libraries, libCppUTest.a's global operator new) lands in
// the counters first. Calls made from inside shared libraries are not seen; programs that do
// not link CppUTest also link locopush_alloc_counter_new, which routes operator new/delete
// through malloc/free so that the standard library's containers are seen too.
#pragma once

#include <cstddef>

namespace locopush::testing {

struct HeapCounts {
  std::size_t mallocs = 0;   ///< malloc, and the aligned variants
  std::size_t callocs = 0;
  std::size_t reallocs = 0;
  std::size_t frees = 0;     ///< free(non-null)

  std::size_t allocations() const { return mallocs + callocs + reallocs; }
};

// While a window is open, heap calls on any thread are counted. Windows do not nest.
class HeapWindow {
 public:
  HeapWindow();
  ~HeapWindow();
  HeapWindow(const HeapWindow&) = delete;
  HeapWindow& operator=(const HeapWindow&) = delete;

  HeapCounts counts() const;  ///< counts since the window opened
};

// True when the wrapper is linked in and has seen at least one call: lets a test tell
// "zero allocations" from "the counter is not connected".
bool heap_counter_is_live();

}  // namespace locopush::testing
