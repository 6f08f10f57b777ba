// Fuzz target: a point cloud file (PCD through PCL, our header checks
// first) voxelised as `incline map build` does. Every input must give voxels
// or throw MapError: no crash, no hang, memory bounded by the points the
// file holds.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/point_source.hpp"
#include "scratch_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mapping = incline::mapping;
  const std::filesystem::path file = incline::fuzz::scratch_file(data, size, "cloud.pcd");
  try {
    (void)mapping::voxelise_file(file, 0.25);
  } catch (const mapping::MapError&) {
    // The expected answer to a bad file.
  }
  return 0;
}
