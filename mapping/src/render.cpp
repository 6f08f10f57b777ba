#include "incline/mapping/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <png.h>

#include "incline/mapping/octree_io.hpp"

namespace incline::mapping {
namespace {

namespace fs = std::filesystem;
using Rgb = std::array<std::uint8_t, 3>;

/// A 5 x 7 pixel font for the few characters the legend needs; each row is
/// five bits, the leftmost pixel in bit 4.
const std::map<char, std::array<std::uint8_t, 7>>& font() {
  static const std::map<char, std::array<std::uint8_t, 7>> glyphs{
      {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},
      {'2', {14, 17, 1, 2, 4, 8, 31}},     {'3', {31, 2, 4, 2, 1, 17, 14}},
      {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
      {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},
      {'8', {14, 17, 17, 14, 17, 17, 14}}, {'9', {14, 17, 17, 15, 1, 2, 12}},
      {'.', {0, 0, 0, 0, 0, 12, 12}},      {'-', {0, 0, 0, 31, 0, 0, 0}},
      {' ', {0, 0, 0, 0, 0, 0, 0}},        {'m', {0, 0, 26, 21, 21, 21, 21}},
      {'o', {0, 0, 14, 17, 17, 17, 14}},   {'b', {16, 16, 22, 25, 17, 17, 30}},
      {'s', {0, 0, 14, 16, 14, 1, 30}},    {'t', {8, 8, 28, 8, 8, 9, 6}},
      {'a', {0, 0, 14, 1, 15, 17, 15}},    {'c', {0, 0, 14, 16, 16, 17, 14}},
      {'l', {12, 4, 4, 4, 4, 4, 14}},      {'e', {0, 0, 14, 17, 31, 16, 14}},
      {'u', {0, 0, 17, 17, 17, 19, 13}},   {'n', {0, 0, 22, 25, 17, 17, 17}},
      {'k', {16, 16, 18, 20, 24, 20, 18}}, {'w', {0, 0, 17, 17, 21, 21, 10}},
      {'r', {0, 0, 22, 25, 16, 16, 16}},   {'v', {0, 0, 17, 17, 17, 10, 4}},
      {'i', {4, 0, 12, 4, 4, 4, 14}},      {'d', {1, 1, 13, 19, 17, 17, 15}},
      {'h', {16, 16, 22, 25, 17, 17, 17}}, {'g', {0, 15, 17, 17, 15, 1, 14}}};
  return glyphs;
}

/// Blue (low) through green to yellow (high), after matplotlib's viridis.
Rgb colour(double t) {
  static const std::array<Rgb, 5> stops{
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  t = std::clamp(t, 0.0, 1.0) * (stops.size() - 1);
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(t), stops.size() - 2);
  const double f = t - static_cast<double>(i);
  Rgb out{};
  for (int k = 0; k < 3; ++k) {
    out[k] = static_cast<std::uint8_t>(std::lround(stops[i][k] * (1 - f) + stops[i + 1][k] * f));
  }
  return out;
}

class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), px_(static_cast<std::size_t>(w) * h, Rgb{255, 255, 255}) {}
  void set(int x, int y, Rgb c) {
    if (x >= 0 && y >= 0 && x < w_ && y < h_) px_[static_cast<std::size_t>(y) * w_ + x] = c;
  }
  void fill(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) set(x, y, c);
    }
  }
  void text(int x, int y, const std::string& s, int scale = 2) {
    for (const char ch : s) {
      const auto it = font().find(ch);
      if (it != font().end()) {
        for (int r = 0; r < 7; ++r) {
          for (int c = 0; c < 5; ++c) {
            if ((it->second[r] >> (4 - c)) & 1U)
              fill(x + c * scale, y + r * scale, x + (c + 1) * scale, y + (r + 1) * scale,
                   {0, 0, 0});
          }
        }
      }
      x += 6 * scale;
    }
  }
  void save(const fs::path& path) const {
    FILE* f = std::fopen(path.string().c_str(), "wb");
    if (f == nullptr) throw MapError(path, "cannot open for writing");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
    if (png == nullptr || info == nullptr || setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      std::fclose(f);
      throw MapError(path, "PNG encoding failed");
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, static_cast<png_uint_32>(w_), static_cast<png_uint_32>(h_), 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h_; ++y) {
      png_write_row(png, reinterpret_cast<png_const_bytep>(&px_[static_cast<std::size_t>(y) * w_]));
    }
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fclose(f) != 0) throw MapError(path, "write failed");
  }

 private:
  int w_, h_;
  std::vector<Rgb> px_;
};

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
        col = colour((grid.elevation_m[i] - zmin) / span);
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
    canvas.fill(bx, by + y, bx + 24, by + y + 1, colour(1.0 - y / double(bh - 1)));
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
