// Fuzz target: the map's own files (mapping/): a PGM image (input starting
// with 'P'), a voxel centroids file (starting with "INCC": read at the
// resolution its header says, when that is plausible), a levels file
// (starting with "col,": for a 64 x 64 grid) or an OctoMap file
// (.ot or .bt, told apart by its first line).
// Every input must load or throw MapError: no crash, no hang, no allocation
// beyond what the bytes justify (a PGM's declared size, an octree's nodes).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>

#include <octomap/OcTree.h>

#include "incline/mapping/map.hpp"
#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/pgm.hpp"
#include "scratch_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mapping = incline::mapping;
  const bool pgm = size > 0 && data[0] == 'P';
  const bool centroids = size >= 4 && std::memcmp(data, "INCC", 4) == 0;
  const bool levels = size >= 4 && std::memcmp(data, "col,", 4) == 0;
  const std::filesystem::path file = incline::fuzz::scratch_file(
      data, size,
      pgm ? "map.pgm" : (centroids ? "map_centroids.bin" : (levels ? "map_levels.csv" : "map.ot")));
  try {
    if (levels) {
      mapping::GridGeometry g;
      g.width = g.height = 64;
      (void)mapping::load_levels(file, g).size();
    } else if (centroids) {
      double res = 0.1;
      if (size >= 16) std::memcpy(&res, data + 8, sizeof res);
      if (!mapping::plausible_resolution(res)) res = 0.1;
      (void)mapping::load_centroids(file, res).size();
    } else if (pgm) {
      (void)mapping::read_pgm(file);
    } else {
      (void)mapping::load_octree(file)->getNumLeafNodes();
    }
  } catch (const mapping::MapError&) {
    // The expected answer to a bad file.
  }
  return 0;
}
