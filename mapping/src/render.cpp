#include "incline/mapping/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "incline/mapping/canvas.hpp"
#include "incline/mapping/octree_io.hpp"

namespace incline::mapping {
namespace {

namespace fs = std::filesystem;

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", v);
  return buf;
}

}  // namespace

void render_map(const ElevationGrid& grid, const fs::path& png_path, const RenderOptions& options) {
  const GridGeometry& g = grid.geometry;
  const int s = std::clamp(options.pixels_per_cell, 1, 16);
  float zmin = INFINITY;
  float zmax = -INFINITY;
  for (std::size_t i = 0; i < g.cells(); ++i) {
    if (grid.traversable(i)) {
      zmin = std::min(zmin, grid.elevation_m[i]);
      zmax = std::max(zmax, grid.elevation_m[i]);
    }
  }
  if (!(zmin <= zmax)) zmin = zmax = 0.0F;
  const double span = std::max(1e-6, static_cast<double>(zmax - zmin));
  const int map_w = g.width * s;
  const int map_h = g.height * s;
  const int margin = 16;
  const int panel = 190;
  Canvas canvas(margin + map_w + panel, std::max(map_h + 2 * margin + 40, 300));
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const std::size_t i = grid.index(c, r);
      Rgb col{150, 150, 150};  // unknown
      if (grid.occupancy[i] >= 50) {
        col = {0, 0, 0};
      } else if (grid.traversable(i)) {
        col = viridis((grid.elevation_m[i] - zmin) / span);
      }
      const int y = margin + (g.height - 1 - r) * s;  // north up
      canvas.fill(margin + c * s, y, margin + (c + 1) * s, y + s, col);
    }
  }
  // Colour bar with the elevation range.
  const int bx = margin + map_w + 20;
  const int by = margin + 20;
  const int bh = 180;
  for (int y = 0; y < bh; ++y)
    canvas.fill(bx, by + y, bx + 24, by + y + 1, viridis(1.0 - y / double(bh - 1)));
  canvas.text(bx + 32, by - 6, metres(zmax));
  canvas.text(bx + 32, by + bh - 8, metres(zmin));
  canvas.text(bx, by - 20, "elevation");
  canvas.fill(bx, by + bh + 16, bx + 24, by + bh + 30, {0, 0, 0});
  canvas.text(bx + 32, by + bh + 16, "obstacle");
  canvas.fill(bx, by + bh + 40, bx + 24, by + bh + 54, {150, 150, 150});
  canvas.text(bx + 32, by + bh + 40, "unknown");
  // Scale bar: the largest of 1, 2, 5, 10, 20, 50 m that fits a quarter of the map.
  double bar_m = 1.0;
  for (const double m : {2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) {
    if (m / g.resolution_m * s <= map_w / 4.0) bar_m = m;
  }
  const int bar_px = static_cast<int>(std::lround(bar_m / g.resolution_m * s));
  const int sy = margin + map_h + 14;
  canvas.fill(margin, sy, margin + bar_px, sy + 6, {0, 0, 0});
  char label[32];
  std::snprintf(label, sizeof label, "%g m", bar_m);
  canvas.text(margin + bar_px + 8, sy - 4, label);
  canvas.save(png_path);
}

}  // namespace incline::mapping
