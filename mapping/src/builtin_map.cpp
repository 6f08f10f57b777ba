#include "incline/mapping/builtin_map.hpp"

#include <cmath>

#include <octomap/OcTree.h>

namespace incline::mapping {

void add_box(octomap::OcTree& tree, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const double res = tree.getResolution();
  octomap::OcTreeKey klo;
  octomap::OcTreeKey khi;
  // The keys of the voxels whose centres are the first and last inside.
  if (!tree.coordToKeyChecked(octomap::point3d(static_cast<float>(lo.x() + 0.5 * res),
                                               static_cast<float>(lo.y() + 0.5 * res),
                                               static_cast<float>(lo.z() + 0.5 * res)),
                              klo) ||
      !tree.coordToKeyChecked(octomap::point3d(static_cast<float>(hi.x() - 0.5 * res),
                                               static_cast<float>(hi.y() - 0.5 * res),
                                               static_cast<float>(hi.z() - 0.5 * res)),
                              khi)) {
    return;
  }
  for (unsigned x = klo[0]; x <= khi[0]; ++x) {
    for (unsigned y = klo[1]; y <= khi[1]; ++y) {
      for (unsigned z = klo[2]; z <= khi[2]; ++z) {
        tree.updateNode(
            octomap::OcTreeKey(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                               static_cast<octomap::key_type>(z)),
            true, /*lazy_eval=*/true);
      }
    }
  }
}

void finish_tree(octomap::OcTree& tree) {
  tree.updateInnerOccupancy();
  tree.toMaxLikelihood();
  tree.prune();
}

std::unique_ptr<octomap::OcTree> make_builtin_octree(double resolution_m) {
  auto tree = std::make_unique<octomap::OcTree>(resolution_m);
  const double r = resolution_m;
  auto terrain = [](double x, double y) { return 0.8 * std::sin(x / 6.0) * std::cos(y / 7.0); };
  // Rolling ground, two voxels thick, outside the building's footprint.
  for (double x = -20.0; x < 20.0; x += r) {
    for (double y = -20.0; y < 20.0; y += r) {
      const bool in_building = x >= 4.0 && x < 16.0 && y >= 4.0 && y < 14.0;
      const double top = in_building ? 0.0 : std::floor(terrain(x, y) / r) * r;
      add_box(*tree, {x, y, top - 2 * r}, {x + r, y + r, top});
    }
  }
  // A ramp rising 1 m over 6 m to a 4 x 4 m platform.
  for (double x = -16.0; x < -10.0; x += r) {
    const double top = std::floor(((x + 16.0) / 6.0) / r) * r;
    add_box(*tree, {x, -12.0, -0.4}, {x + r, -9.0, std::max(top, r)});
  }
  add_box(*tree, {-10.0, -13.0, -0.4}, {-6.0, -9.0, 1.0});
  // The building: outer walls 0.2 m thick and 2.6 m high, two inner walls,
  // doors 1 m wide.
  const double h = 2.6;
  add_box(*tree, {4.0, 4.0, 0.0}, {16.0, 4.2, h});
  add_box(*tree, {4.0, 13.8, 0.0}, {16.0, 14.0, h});
  add_box(*tree, {4.0, 4.0, 0.0}, {4.2, 8.0, h});  // west wall with a door 8-9
  add_box(*tree, {4.0, 9.0, 0.0}, {4.2, 14.0, h});
  add_box(*tree, {15.8, 4.0, 0.0}, {16.0, 14.0, h});
  add_box(*tree, {10.0, 4.0, 0.0}, {10.2, 6.0, h});  // inner wall with a door 6-7
  add_box(*tree, {10.0, 7.0, 0.0}, {10.2, 14.0, h});
  add_box(*tree, {4.0, 9.0, 0.0}, {7.0, 9.2, h});  // inner wall with a door 7-8
  add_box(*tree, {8.0, 9.0, 0.0}, {10.0, 9.2, h});
  add_box(*tree, {12.0, 10.0, 0.0}, {14.0, 11.0, 0.8});  // a table-height block
  // Poles and a low wall outside.
  for (const auto& [px, py] : {std::pair{-5.0, 5.0}, {-2.0, 12.0}, {2.0, -8.0}, {12.0, -5.0}}) {
    add_box(*tree, {px, py, terrain(px, py) - 0.2}, {px + 0.3, py + 0.3, 4.0});
  }
  add_box(*tree, {-12.0, 4.0, -1.0}, {-4.0, 4.4, 0.8});
  finish_tree(*tree);
  return tree;
}

}  // namespace incline::mapping
