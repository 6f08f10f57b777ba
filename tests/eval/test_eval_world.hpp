#pragma once
// A small world mesh for the harness's tests: a 20 x 16 m walled yard with a
// ramp up to a platform and a few boxes, built in code.

#include "incline/core/mesh.hpp"

namespace incline::testing {

inline TriangleMesh small_world() {
  TriangleMesh m;
  using V = Eigen::Vector3f;
  m.add_box(V(-10, -8, -0.5F), V(10, 8, 0));      // floor, top at z = 0
  m.add_box(V(-10, -8.2F, -0.5F), V(10, -8, 2));  // walls
  m.add_box(V(-10, 8, -0.5F), V(10, 8.2F, 2));
  m.add_box(V(-10.2F, -8, -0.5F), V(-10, 8, 2));
  m.add_box(V(10, -8, -0.5F), V(10.2F, 8, 2));
  m.add_box(V(-5, 3, 0), V(-4, 4, 1.5F));  // boxes
  m.add_box(V(2, -5, 0), V(3.5F, -4, 1.0F));
  m.add_box(V(6, 4, 0), V(6.5F, 6, 2.0F));
  // A solid ramp along +x from x = 0 to 4 up to 0.5 m, then a platform.
  m.add_quad(V(0, -1.5F, 0), V(4, -1.5F, 0.5F), V(4, 1.5F, 0.5F), V(0, 1.5F, 0));
  m.add_triangle(V(0, -1.5F, 0), V(4, -1.5F, 0), V(4, -1.5F, 0.5F));
  m.add_triangle(V(0, 1.5F, 0), V(4, 1.5F, 0.5F), V(4, 1.5F, 0));
  m.add_box(V(4, -1.5F, 0), V(7, 1.5F, 0.5F));
  return m;
}

}  // namespace incline::testing
