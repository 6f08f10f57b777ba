#pragma once
/// \file
/// A small RGB raster with lines, rectangles and a bitmap font, saved as PNG:
/// what the map renderer and the evaluation plots draw on.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace incline::mapping {

using Rgb = std::array<std::uint8_t, 3>;
inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};

/// Blue (low) through green to yellow (high) for t in [0, 1], after
/// matplotlib's viridis.
Rgb viridis(double t);

/// An image, (0, 0) at the top left; drawing outside it is clipped.
class Canvas {
 public:
  Canvas(int w, int h);
  [[nodiscard]] int width() const { return w_; }
  [[nodiscard]] int height() const { return h_; }
  void set(int x, int y, Rgb c);
  /// Fills [x0, x1) x [y0, y1).
  void fill(int x0, int y0, int x1, int y1, Rgb c);
  /// A line from (x0, y0) to (x1, y1), `width` pixels wide.
  void line(int x0, int y0, int x1, int y1, Rgb c, int width = 1);
  /// Text in a 5 x 7 font scaled by `scale`, top-left at (x, y); lower-case
  /// letters, digits and . - : ( ) / , + D (others are left blank).
  void text(int x, int y, const std::string& s, int scale = 2, Rgb c = kBlack);
  /// Writes the PNG; throws MapError naming the file on failure.
  void save(const std::filesystem::path& path) const;

 private:
  int w_, h_;
  std::vector<Rgb> px_;
};

}  // namespace incline::mapping
