// Catches heap calls after the loop has started, in a program linked with the guard.
//
// Linking `locopush_alloc_guard` adds -Wl,--wrap=... for malloc, calloc, realloc, free, the
// aligned variants and the global allocation and deallocation functions of C++ (by their
// mangled names), so every such call from the program's statically linked code - the
// firmware, the HAL, the solvers, inlined standard-library templates - goes through the
// guard first. Calls made inside shared libraries (glibc's own stdio buffers, libstdc++'s
// internals) are not seen: the link-time wrap only redirects references the linker resolves.
//
// Disarmed (the default), the wrappers just pass through. Armed, each allocation is counted
// (Count) or ends the program with a message on stderr (Abort).
#pragma once

#include <cstdint>


namespace locopush::robot {

/// What the guard does with a heap call while armed.
enum class AllocGuardMode : std::uint8_t { Count, Abort };
const char* to_string(AllocGuardMode m);

struct AllocCounts {
  std::uint64_t allocations = 0;  ///< malloc, calloc, realloc, aligned forms, C++ allocation
  std::uint64_t frees = 0;        ///< free and C++ deallocation of non-null pointers
};

void alloc_guard_arm(AllocGuardMode mode);
void alloc_guard_disarm();
bool alloc_guard_armed();
/// Counts since the last arm().
AllocCounts alloc_guard_counts();

}  // namespace locopush::robot
