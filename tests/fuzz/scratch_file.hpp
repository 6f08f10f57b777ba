#pragma once
// The readers under fuzz take a path: the input written to one scratch file
// per process (and suffix), overwritten by each input.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace incline::fuzz {

inline std::filesystem::path scratch_file(const std::uint8_t* data, std::size_t size,
                                          const std::string& name) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("incline_fuzz_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return file;
}

}  // namespace incline::fuzz
