#include "incline/mapping/canvas.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include <png.h>

#include "incline/mapping/octree_io.hpp"

namespace incline::mapping {
namespace {

/// A 5 x 7 pixel font for the characters labels need; each row is five
/// bits, the leftmost pixel in bit 4.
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
      {'h', {16, 16, 22, 25, 17, 17, 17}}, {'g', {0, 15, 17, 17, 15, 1, 14}},
      {'f', {6, 9, 8, 28, 8, 8, 8}},       {'p', {0, 0, 30, 17, 30, 16, 16}},
      {'q', {0, 0, 13, 19, 15, 1, 1}},     {'x', {0, 0, 17, 10, 4, 10, 17}},
      {'y', {0, 0, 17, 17, 15, 1, 14}},    {'z', {0, 0, 31, 2, 4, 8, 31}},
      {'j', {2, 0, 6, 2, 2, 18, 12}},      {':', {0, 12, 12, 0, 12, 12, 0}},
      {'(', {2, 4, 8, 8, 8, 4, 2}},        {')', {8, 4, 2, 2, 2, 4, 8}},
      {'/', {1, 1, 2, 4, 8, 16, 16}},      {'D', {28, 18, 17, 17, 17, 18, 28}},
      {',', {0, 0, 0, 0, 12, 4, 8}},       {'+', {0, 4, 4, 31, 4, 4, 0}}};
  return glyphs;
}

}  // namespace

/// Blue (low) through green to yellow (high), after matplotlib's viridis.
Rgb viridis(double t) {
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

Canvas::Canvas(int w, int h)
    : w_(w), h_(h), px_(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), kWhite) {}

void Canvas::set(int x, int y, Rgb c) {
  if (x >= 0 && y >= 0 && x < w_ && y < h_) {
    px_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x)] =
        c;
  }
}

void Canvas::fill(int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) set(x, y, c);
  }
}

void Canvas::line(int x0, int y0, int x1, int y1, Rgb c, int width) {
  // Bresenham, with a square pen of `width` pixels.
  const int dx = std::abs(x1 - x0);
  const int dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1;
  const int sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  const int lo = -(width - 1) / 2;
  const int hi = width / 2;
  for (;;) {
    fill(x0 + lo, y0 + lo, x0 + hi + 1, y0 + hi + 1, c);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

void Canvas::text(int x, int y, const std::string& s, int scale, Rgb c) {
  for (const char ch : s) {
    const auto it = font().find(ch);
    if (it != font().end()) {
      for (int r = 0; r < 7; ++r) {
        for (int col = 0; col < 5; ++col) {
          if ((it->second[static_cast<std::size_t>(r)] >> (4 - col)) & 1U) {
            fill(x + col * scale, y + r * scale, x + (col + 1) * scale, y + (r + 1) * scale, c);
          }
        }
      }
    }
    x += 6 * scale;
  }
}

void Canvas::save(const std::filesystem::path& path) const {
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
    png_write_row(png, reinterpret_cast<png_const_bytep>(
                           &px_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_)]));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw MapError(path, "write failed");
}

}  // namespace incline::mapping
