#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "incline/raycast/voxel_grid.hpp"
#include "test_maps.hpp"

namespace incline::raycast {
namespace {

using incline::testing::tree_with;

TEST(VoxelGrid, MatchesOctreeOccupancyIncludingPrunedLeaves) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    raycast::add_box(t, {1.6, 1.6, 1.6}, {3.2, 3.2, 3.2});   // prunes to one coarse leaf
    raycast::add_box(t, {-0.3, 0.0, 0.0}, {0.2, 0.1, 0.4});  // a small irregular box
  });
  const VoxelGrid grid(*tree);
  EXPECT_EQ(grid.occupied_count(), 16U * 16U * 16U + 5U * 1U * 4U);
  EXPECT_EQ(grid.occupied_leaves(), 1U + 5U * 1U * 4U);  // the cube is one pruned leaf
  // Every voxel of the bounding box plus a margin agrees with the tree.
  const VoxelKey lo = grid.min_key();
  const VoxelKey hi = grid.max_key();
  std::size_t checked = 0;
  for (int x = lo[0] - 2; x <= hi[0] + 2; ++x) {
    for (int y = lo[1] - 2; y <= hi[1] + 2; ++y) {
      for (int z = lo[2] - 2; z <= hi[2] + 2; ++z) {
        const octomap::OcTreeNode* n = tree->search(
            octomap::OcTreeKey(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                               static_cast<octomap::key_type>(z)));
        const bool expected = n != nullptr && tree->isNodeOccupied(n);
        ASSERT_EQ(grid.occupied(x, y, z), expected) << x << " " << y << " " << z;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 4000U);
  EXPECT_NEAR(grid.min_corner().x(), -0.3, 1e-9);
  EXPECT_NEAR(grid.max_corner().z(), 3.2, 1e-9);
}

TEST(VoxelGrid, ForEachVisitsEveryOccupiedVoxelOnce) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    raycast::add_box(t, {0.0, 0.0, 0.0}, {1.0, 0.3, 0.2});
  });
  const VoxelGrid grid(*tree);
  std::size_t n = 0;
  grid.for_each_occupied([&](const VoxelKey& k) {
    EXPECT_TRUE(grid.occupied(k));
    ++n;
  });
  EXPECT_EQ(n, 10U * 3U * 2U);
  EXPECT_EQ(n, grid.occupied_count());
}

TEST(VoxelGrid, KeySpaceRoundsLikeOctomap) {
  const octomap::OcTree tree(0.1);
  KeySpace frame;
  frame.resolution = 0.1;
  for (const double x : {-3276.7, -12.34, -0.1, -0.05, -1e-9, 0.0, 0.05, 0.1, 0.15, 7.77, 3276.7}) {
    octomap::OcTreeKey okey;
    ASSERT_TRUE(tree.coordToKeyChecked(octomap::point3d(static_cast<float>(x), 0, 0), okey));
    int key = 0;
    ASSERT_TRUE(frame.key_of(static_cast<double>(static_cast<float>(x)), key));
    EXPECT_EQ(key, okey[0]) << x;
    EXPECT_DOUBLE_EQ(frame.centre(key), tree.keyToCoord(okey[0]));
  }
  int key = 0;
  EXPECT_FALSE(frame.key_of(3276.9, key));
  EXPECT_FALSE(frame.key_of(-3276.9, key));
}

}  // namespace
}  // namespace incline::raycast

// A valid tree whose one occupied leaf sits at depth 6 stands for 1024^3
// voxels: refused at once with the count, not expanded for a minute.
TEST(VoxelGrid, RefusesCoarseLeavesThatExpandPastItsLimit) {
  octomap::OcTree tree(0.1);
  tree.updateNode(octomap::point3d(0.05F, 0.05F, 0.05F), false);  // creates the root
  octomap::OcTreeNode* node = tree.getRoot();
  ASSERT_NE(node, nullptr);
  // A path that the free voxel's does not take: its key (2^15 on each
  // axis) goes through the root's child 7; this one through child 0.
  ASSERT_FALSE(tree.nodeChildExists(node, 0));
  for (int depth = 1; depth <= 6; ++depth) node = tree.createNodeChild(node, depth == 1 ? 0 : 7);
  node->setLogOdds(2.0F);
  tree.updateInnerOccupancy();
  try {
    const incline::raycast::VoxelGrid grid(tree);
    FAIL() << "expected an error, got " << grid.occupied_count() << " voxels";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("expand to 1073741824 voxels"), std::string::npos) << what;
    EXPECT_NE(what.find("1024^3"), std::string::npos) << what;
  }
}
