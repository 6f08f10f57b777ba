#include "incline/eval/world.hpp"

#include <algorithm>
#include <cmath>

#include <octomap/OcTree.h>

#include "incline/eval/outdoor_world.hpp"
#include "incline/mapping/point_source.hpp"
#include "incline/raycast/octree_boxes.hpp"

namespace incline::eval {
namespace {

using V = Eigen::Vector3f;

constexpr double kHalfSize = 30.0;  // the world spans [-30, 30]^2

/// 0 inside the axis-aligned rectangle, rising smoothly to 1 at `band` m out.
double flatten(double x, double y, double x0, double x1, double y0, double y1, double band) {
  const double dx = std::max({x0 - x, 0.0, x - x1});
  const double dy = std::max({y0 - y, 0.0, y - y1});
  const double t = std::clamp(std::hypot(dx, dy) / band, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

/// The ground height of the built-in world's terrain: long rolling waves, a
/// hill in the south-east, a hollow in the north-west, flat around the
/// building and the outdoor ramp.
double terrain_z(double x, double y) {
  const double waves = 0.8 * std::sin(x / 8.0) * std::cos(y / 10.0);
  const double hill = 1.6 * std::exp(-((x - 14.0) * (x - 14.0) + (y + 14.0) * (y + 14.0)) / 50.0);
  const double hollow =
      -1.0 * std::exp(-((x + 16.0) * (x + 16.0) + (y - 15.0) * (y - 15.0)) / 40.0);
  return (waves + hill + hollow) * flatten(x, y, -10.0, 10.0, -8.0, 8.0, 6.0) *
         flatten(x, y, 11.0, 28.0, 4.0, 11.0, 4.0);
}

/// A box standing on the terrain at (x, y): from 0.3 m below the lowest
/// ground under its corners to `height` above the ground at its centre.
void standing_box(TriangleMesh& m, double x0, double y0, double x1, double y1, double height) {
  const double low =
      std::min({terrain_z(x0, y0), terrain_z(x1, y0), terrain_z(x0, y1), terrain_z(x1, y1)}) - 0.3;
  const double top = terrain_z(0.5 * (x0 + x1), 0.5 * (y0 + y1)) + height;
  m.add_box(V(static_cast<float>(x0), static_cast<float>(y0), static_cast<float>(low)),
            V(static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(top)));
}

/// A wedge over [x0, x1] x [y0, y1] rising along +x from z0 to z1, closed
/// underneath down to `base`.
void ramp_x(TriangleMesh& m, float x0, float x1, float y0, float y1, float z0, float z1,
            float base) {
  m.add_quad(V(x0, y0, z0), V(x1, y0, z1), V(x1, y1, z1), V(x0, y1, z0));      // slope
  m.add_quad(V(x0, y0, base), V(x1, y0, base), V(x1, y0, z1), V(x0, y0, z0));  // side y0
  m.add_quad(V(x0, y1, base), V(x0, y1, z0), V(x1, y1, z1), V(x1, y1, base));  // side y1
  m.add_quad(V(x1, y0, base), V(x1, y1, base), V(x1, y1, z1), V(x1, y0, z1));  // high end
}

}  // namespace

TriangleMesh make_builtin_world() {
  TriangleMesh m;
  // Terrain: a height field at 0.5 m.
  const double step = 0.5;
  const int n = static_cast<int>(2.0 * kHalfSize / step);
  const auto vertex = [&](int i, int j) {
    const double x = -kHalfSize + step * i;
    const double y = -kHalfSize + step * j;
    return V(static_cast<float>(x), static_cast<float>(y), static_cast<float>(terrain_z(x, y)));
  };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      m.add_quad(vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1));
    }
  }
  // A 1.2 m boundary wall following the terrain, in 1 m segments.
  for (double s = -kHalfSize; s < kHalfSize - 1e-9; s += 1.0) {
    standing_box(m, s, -kHalfSize, s + 1.0, -kHalfSize + 0.2, 1.2);
    standing_box(m, s, kHalfSize - 0.2, s + 1.0, kHalfSize, 1.2);
    standing_box(m, -kHalfSize, s, -kHalfSize + 0.2, s + 1.0, 1.2);
    standing_box(m, kHalfSize - 0.2, s, kHalfSize, s + 1.0, 1.2);
  }
  // The building, x in [-8, 8], y in [-6, 6], walls 0.2 m thick, 2.8 m high,
  // on flat ground (z = 0). Doors are 1.2 m gaps.
  const float h = 2.8F;
  const float b = -0.3F;
  m.add_box(V(-8.0F, -6.0F, b), V(-4.6F, -5.8F, h));  // south wall, door at x -4.6..-3.4
  m.add_box(V(-3.4F, -6.0F, b), V(8.0F, -5.8F, h));
  m.add_box(V(-8.0F, 5.8F, b), V(8.0F, 6.0F, h));    // north wall
  m.add_box(V(-8.0F, -5.8F, b), V(-7.8F, 5.8F, h));  // west wall
  m.add_box(V(7.8F, -5.8F, b), V(8.0F, -3.6F, h));   // east wall, door at y -3.6..-2.4
  m.add_box(V(7.8F, -2.4F, b), V(8.0F, 5.8F, h));
  m.add_box(V(-0.1F, -5.8F, b), V(0.1F, -0.6F, h));  // inner wall, door at y -0.6..0.6
  m.add_box(V(-0.1F, 0.6F, b), V(0.1F, 5.8F, h));
  // Furniture-like blocks in the west room.
  m.add_box(V(-7.0F, 3.5F, b), V(-5.0F, 5.0F, 0.8F));
  m.add_box(V(-2.5F, -5.0F, b), V(-1.5F, -3.0F, 1.6F));
  // The raised floor in the east room: 0.6 m up, reached by a ramp along +x.
  m.add_box(V(5.0F, 1.0F, b), V(7.8F, 5.8F, 0.6F));
  ramp_x(m, 1.5F, 5.0F, 2.2F, 4.6F, 0.0F, 0.6F, b);
  // Outdoors: a ramp rising 1.2 m over 8 m to a 4 x 5 m platform.
  ramp_x(m, 14.0F, 22.0F, 6.0F, 9.0F, -0.02F, 1.2F, -0.5F);
  m.add_box(V(22.0F, 5.0F, -0.5F), V(26.0F, 10.0F, 1.2F));
  // Poles, 3 m, and trees: a trunk and a canopy.
  const double poles[][2] = {{-12, -4}, {-15, 6}, {11, -8}, {4, -12}, {-6, 12}, {18, 0}, {-20, -8}};
  for (const auto& p : poles)
    standing_box(m, p[0] - 0.15, p[1] - 0.15, p[0] + 0.15, p[1] + 0.15, 3.0);
  const double trees[][2] = {{-20, -18}, {20, 18}, {-22, 8}, {10, 20}, {2, -20}};
  for (const auto& t : trees) {
    standing_box(m, t[0] - 0.2, t[1] - 0.2, t[0] + 0.2, t[1] + 0.2, 2.0);
    const auto z = static_cast<float>(terrain_z(t[0], t[1]));
    m.add_box(V(static_cast<float>(t[0] - 1.25), static_cast<float>(t[1] - 1.25), z + 2.0F),
              V(static_cast<float>(t[0] + 1.25), static_cast<float>(t[1] + 1.25), z + 3.5F));
  }
  return m;
}

std::vector<Eigen::Vector2d> builtin_route() {
  return {{-4.0, -8.0},  {-4.0, -3.0}, {-1.5, 0.0}, {2.0, 0.0},   {0.8, 3.4},
          {6.5, 3.4},    {0.8, 3.4},   {3.0, -3.0}, {10.0, -3.0}, {14.0, -9.0},
          {19.0, -14.0}, {19.0, 0.0},  {11.5, 7.5}, {24.0, 7.5}};
}

Eigen::Vector3d builtin_route_start() { return {-4.0, -13.0, 1.5707963267948966}; }

TriangleMesh load_world(const std::string& world) {
  if (world == "builtin") return make_builtin_world();
  if (const auto outdoor = parse_outdoor_spec(world)) return OutdoorWorld(*outdoor).mesh();
  return mapping::load_mesh(world);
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
      raycast::add_box(*tree, {x, y, top - 2 * r}, {x + r, y + r, top});
    }
  }
  // A ramp rising 1 m over 6 m to a 4 x 4 m platform.
  for (double x = -16.0; x < -10.0; x += r) {
    const double top = std::floor(((x + 16.0) / 6.0) / r) * r;
    raycast::add_box(*tree, {x, -12.0, -0.4}, {x + r, -9.0, std::max(top, r)});
  }
  raycast::add_box(*tree, {-10.0, -13.0, -0.4}, {-6.0, -9.0, 1.0});
  // The building: outer walls 0.2 m thick and 2.6 m high, two inner walls,
  // doors 1 m wide.
  const double h = 2.6;
  raycast::add_box(*tree, {4.0, 4.0, 0.0}, {16.0, 4.2, h});
  raycast::add_box(*tree, {4.0, 13.8, 0.0}, {16.0, 14.0, h});
  raycast::add_box(*tree, {4.0, 4.0, 0.0}, {4.2, 8.0, h});  // west wall with a door 8-9
  raycast::add_box(*tree, {4.0, 9.0, 0.0}, {4.2, 14.0, h});
  raycast::add_box(*tree, {15.8, 4.0, 0.0}, {16.0, 14.0, h});
  raycast::add_box(*tree, {10.0, 4.0, 0.0}, {10.2, 6.0, h});  // inner wall with a door 6-7
  raycast::add_box(*tree, {10.0, 7.0, 0.0}, {10.2, 14.0, h});
  raycast::add_box(*tree, {4.0, 9.0, 0.0}, {7.0, 9.2, h});  // inner wall with a door 7-8
  raycast::add_box(*tree, {8.0, 9.0, 0.0}, {10.0, 9.2, h});
  raycast::add_box(*tree, {12.0, 10.0, 0.0}, {14.0, 11.0, 0.8});  // a table-height block
  // Poles and a low wall outside.
  for (const auto& [px, py] : {std::pair{-5.0, 5.0}, {-2.0, 12.0}, {2.0, -8.0}, {12.0, -5.0}}) {
    raycast::add_box(*tree, {px, py, terrain(px, py) - 0.2}, {px + 0.3, py + 0.3, 4.0});
  }
  raycast::add_box(*tree, {-12.0, 4.0, -1.0}, {-4.0, 4.4, 0.8});
  raycast::finish_tree(*tree);
  return tree;
}

}  // namespace incline::eval
