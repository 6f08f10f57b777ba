// Fuzz target: a mesh file (through Assimp, our index and range checks
// after it) voxelised as `incline map build` and `simulate --world` do. The
// first byte picks the format (OBJ, PLY, STL, COLLADA); the rest is the
// file. Every input must give voxels or throw MapError: no crash, no hang,
// memory bounded (issue "hostile input": a PLY face indexing past its
// vertices crashed, a triangle at 1e30 overflowed).

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/point_source.hpp"
#include "scratch_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mapping = incline::mapping;
  if (size < 1) return 0;
  static const std::array<std::string, 4> kNames{"mesh.obj", "mesh.ply", "mesh.stl", "mesh.dae"};
  const std::filesystem::path file =
      incline::fuzz::scratch_file(data + 1, size - 1, kNames[data[0] % kNames.size()]);
  try {
    // Coarse: a fuzzed vertex may put a triangle kilometres across; the
    // voxel count it asks for is what the bound is about, not the cost of
    // a fine grid.
    (void)mapping::voxelise_file(file, 1.0);
  } catch (const mapping::MapError&) {
    // The expected answer to a bad file.
  } catch (const std::invalid_argument&) {
    // The voxeliser's answer to triangles it cannot use.
  }
  return 0;
}
