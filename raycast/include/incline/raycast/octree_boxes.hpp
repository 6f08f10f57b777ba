#pragma once
/// \file
/// OcTrees laid out in code from boxes: the scenes of the casters' tests and
/// benchmarks, and the evaluation's built-in site.

#include <Eigen/Core>

namespace octomap {
class OcTree;
}

namespace incline::raycast {

/// Marks occupied every voxel of `tree` whose centre lies in [lo, hi)
/// (metres). Call `finish_tree` once all boxes are in.
void add_box(octomap::OcTree& tree, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// Updates inner nodes and prunes, so that uniform regions become coarse
/// leaves as in a map OctoMap saved.
void finish_tree(octomap::OcTree& tree);

}  // namespace incline::raycast
