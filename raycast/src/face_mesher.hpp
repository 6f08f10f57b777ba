#pragma once
// Exposed-face extraction and greedy merging for the Embree backend.

#include <cstdint>
#include <vector>

#include "incline/raycast/voxel_centroids.hpp"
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
  /// Where the face lies: kDefaultInset = CasterParams::face_inset_voxels
  /// from the voxel's outer face, else inset_level / 254 of a voxel.
  std::uint8_t inset_level{kDefaultInset};
  static constexpr std::uint8_t kDefaultInset = 255;
};

/// Every voxel face of `grid` whose neighbour across it is not occupied; with
/// `merge`, coplanar faces of one orientation are merged into maximal
/// rectangles (rows first, then extended over rows), else one quad per face.
/// With `centroids`, a listed voxel's face takes the inset of its centroid
/// on the face's axis (FaceQuad::inset_level) and merges only with faces of
/// the same inset.
std::vector<FaceQuad> exposed_faces(const VoxelGrid& grid, bool merge,
                                    const VoxelCentroids* centroids = nullptr);

}  // namespace incline::raycast::detail
