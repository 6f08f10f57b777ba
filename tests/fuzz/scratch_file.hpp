#pragma once
// The readers under fuzz take a path: the input written to one scratch file
// per process (and suffix), overwritten by each input.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace incline::fuzz {

/// Writes `size` bytes at `data` to `file`, replacing what it held.
inline void write_file(const std::filesystem::path& file, const void* data, std::size_t size) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}
inline void write_file(const std::filesystem::path& file, const std::string& text) {
  write_file(file, text.data(), text.size());
}
inline void write_file(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes) {
  write_file(file, bytes.data(), bytes.size());
}

inline std::filesystem::path scratch_file(const std::uint8_t* data, std::size_t size,
                                          const std::string& name) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("incline_fuzz_" + std::to_string(::getpid()) + "_" + name);
  write_file(file, data, size);
  return file;
}

}  // namespace incline::fuzz
