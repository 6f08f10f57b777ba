#pragma once
/// \file
/// OctoMaps built in code: the built-in test site that needs no files, and
/// the helper that tests use to build small maps.

#include <memory>

#include <Eigen/Core>

namespace octomap {
class OcTree;
}

namespace incline::mapping {

/// Marks occupied every voxel of `tree` whose centre lies in [lo, hi)
/// (metres). Call `finish_tree` once all boxes are in.
void add_box(octomap::OcTree& tree, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// Updates inner nodes and prunes, so that uniform regions become coarse
/// leaves as in a map OctoMap saved.
void finish_tree(octomap::OcTree& tree);

/// A 40 x 40 m non-planar site at `resolution_m`: rolling terrain (a solid
/// ground layer two voxels thick following z = 0.8 sin(x/6) cos(y/7)), a
/// ramp up to a raised platform, a building with four rooms, doors and a
/// flat roofless interior, a few poles and a low wall. Deterministic.
std::unique_ptr<octomap::OcTree> make_builtin_octree(double resolution_m = 0.1);

}  // namespace incline::mapping
