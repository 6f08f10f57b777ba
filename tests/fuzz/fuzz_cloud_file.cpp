// Fuzz target: a point cloud file (PCD through PCL, our header checks
// first) voxelised as `incline map build` does. Every input must give voxels
// or throw MapError: no crash, no hang, memory bounded by the points the
// file holds.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/point_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mapping = incline::mapping;
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("incline_fuzz_cloud_" + std::to_string(::getpid()) + ".pcd");
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    (void)mapping::voxelise_file(file, 0.25);
  } catch (const mapping::MapError&) {
    // The expected answer to a bad file.
  }
  return 0;
}
