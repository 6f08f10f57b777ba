// Fuzz target: the map's own files (mapping/): a PGM image (input starting
// with 'P') or an OctoMap file (.ot or .bt, told apart by its first line).
// Every input must load or throw MapError: no crash, no hang, no allocation
// beyond what the bytes justify (a PGM's declared size, an octree's nodes).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include <octomap/OcTree.h>

#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/pgm.hpp"
#include "scratch_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace mapping = incline::mapping;
  const bool pgm = size > 0 && data[0] == 'P';
  const std::filesystem::path file =
      incline::fuzz::scratch_file(data, size, pgm ? "map.pgm" : "map.ot");
  try {
    if (pgm) {
      (void)mapping::read_pgm(file);
    } else {
      (void)mapping::load_octree(file)->getNumLeafNodes();
    }
  } catch (const mapping::MapError&) {
    // The expected answer to a bad file.
  }
  return 0;
}
