#pragma once
// Exposed-face extraction and greedy merging for the Embree backend.

#include <cstdint>
#include <vector>

#include "incline/raycast/voxel_grid.hpp"

namespace incline::raycast::detail {

/// One rectangle of exposed voxel faces. It lies on the face of the occupied
/// voxels with key `layer` on axis `axis` that looks towards `sign`
/// (+1: the voxels' upper face on that axis). It covers keys [u0, u1] on axis
/// (axis + 1) % 3 and [w0, w1] on axis (axis + 2) % 3, inclusive.
struct FaceQuad {
  std::uint8_t axis;
  std::int8_t sign;
  std::uint16_t layer;
  std::uint16_t u0, u1, w0, w1;
};

/// Every voxel face of `grid` whose neighbour across it is not occupied; with
/// `merge`, coplanar faces of one orientation are merged into maximal
/// rectangles (rows first, then extended over rows), else one quad per face.
std::vector<FaceQuad> exposed_faces(const VoxelGrid& grid, bool merge);

}  // namespace incline::raycast::detail
