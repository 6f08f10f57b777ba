#pragma once
// Small OcTrees built in code for the tests.

#include <memory>

#include <octomap/OcTree.h>

#include "incline/raycast/octree_boxes.hpp"

namespace incline::testing {

/// An OcTree at `res` with nothing in it.
inline std::unique_ptr<octomap::OcTree> empty_tree(double res = 0.1) {
  return std::make_unique<octomap::OcTree>(res);
}

/// A tree holding the boxes `add` puts in, pruned.
template <class F>
std::unique_ptr<octomap::OcTree> tree_with(F&& add, double res = 0.1) {
  auto tree = empty_tree(res);
  add(*tree);
  raycast::finish_tree(*tree);
  return tree;
}

}  // namespace incline::testing
