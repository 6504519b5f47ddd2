// Reading a whole text file into a caller's fixed buffer with open/read, and resolving a file
// named in a config relative to the config's folder. No heap.
#pragma once

#include <cstddef>
#include <cstdint>

namespace locopush::robot {

enum class ReadStatus : std::uint8_t { Ok, CannotOpen, TooBig, ReadError };
const char* to_string(ReadStatus s);

struct ReadResult {
  ReadStatus status = ReadStatus::Ok;
  int error = 0;        ///< errno for CannotOpen and ReadError
  std::size_t size = 0; ///< bytes in the buffer (a NUL follows them when Ok)
};

/// Reads all of `path` into `buffer`; TooBig if it does not fit in capacity - 1 bytes.
ReadResult read_text_file(const char* path, char* buffer, std::size_t capacity);

/// `name` if it is absolute, else the folder of `base_file` joined with `name`. False if the
/// result does not fit in `capacity`.
bool resolve_relative(const char* base_file, const char* name, char* out, std::size_t capacity);

}  // namespace locopush::robot
