#pragma once
// Figures drawn with Cairo: a white page, plot axes with ticks and units,
// legends, colour bars, scale bars and rasters of map cells, saved as PNG.
// What the evaluation's pictures (plots.cpp, render.cpp) are made of.

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <cairo.h>

#include "incline/mapping/map.hpp"

namespace incline::eval::figure {

/// A colour, each channel in [0, 1].
struct Colour {
  double r{0.0}, g{0.0}, b{0.0};
};
inline constexpr Colour kBlack{0.0, 0.0, 0.0};
inline constexpr Colour kGrey{0.59, 0.59, 0.59};  // unknown cells
inline constexpr Colour kRed{0.86, 0.12, 0.12};
inline constexpr Colour kBlue{0.12, 0.35, 0.78};
inline constexpr Colour kGreen{0.12, 0.59, 0.24};

/// Blue (low) through green to yellow (high) for t in [0, 1], after
/// matplotlib's viridis.
Colour viridis(double t);

/// A page of `width` x `height` pixels, white, (0, 0) at the top left.
class Page {
 public:
  /// Throws std::invalid_argument for a size Cairo cannot hold (0 or over
  /// 32767 pixels a side).
  Page(int width, int height);
  ~Page();
  Page(const Page&) = delete;
  Page& operator=(const Page&) = delete;

  [[nodiscard]] cairo_t* cr() const { return cr_; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  /// Writes the PNG. Throws mapping::MapError naming the file on failure.
  void save(const std::filesystem::path& path) const;

 private:
  int width_, height_;
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

/// Text of `size_px` in the page's sans-serif font; `anchor_x` 0 puts its
/// left end at x, 0.5 its middle, 1 its right end; y is the baseline.
void text(cairo_t* cr, double x, double y, const std::string& s, double size_px = 13.0,
          double anchor_x = 0.0, const Colour& c = kBlack);

/// "Round" tick values (1, 2 or 5 times a power of ten apart) covering
/// [lo, hi] with about `count` ticks.
std::vector<double> ticks(double lo, double hi, int count = 6);

/// A tick value as text with as many decimals as the step between ticks needs.
std::string tick_label(double value, double step);

/// A plot area: data (x, y) in [x_lo, x_hi] x [y_lo, y_hi] drawn into the
/// pixel rectangle at (left, top) of `width` x `height`, y up.
struct Axes {
  double left{0.0}, top{0.0}, width{1.0}, height{1.0};
  double x_lo{0.0}, x_hi{1.0}, y_lo{0.0}, y_hi{1.0};
  [[nodiscard]] double px(double x) const { return left + (x - x_lo) / (x_hi - x_lo) * width; }
  [[nodiscard]] double py(double y) const {
    return top + height - (y - y_lo) / (y_hi - y_lo) * height;
  }
};

/// The frame of `axes`, ticks and tick labels on the left and bottom, and
/// the axis labels (with their units, e.g. "time, s").
void draw_axes(cairo_t* cr, const Axes& axes, const std::string& x_label,
               const std::string& y_label);

/// A polyline through (xs[i], ys[i]) inside `axes` (clipped to it).
void draw_line(cairo_t* cr, const Axes& axes, const std::vector<double>& xs,
               const std::vector<double>& ys, const Colour& c, double width_px);

/// One legend entry: a line (or a filled box when `box`) and its label.
struct LegendEntry {
  std::string label;
  Colour colour;
  bool box{false};
  double line_width_px{2.0};
};
/// The entries one under another, top-left at (x, y), on a framed white box.
void draw_legend(cairo_t* cr, double x, double y, const std::vector<LegendEntry>& entries);

/// A vertical colour bar (viridis, `lo` at the bottom) with ticks and a title.
void draw_colour_bar(cairo_t* cr, double x, double y, double width, double height, double lo,
                     double hi, const std::string& title);

/// A scale bar of the largest of 1, 2, 5, 10, 20, 50, 100 m that is at most
/// `max_px` long at `px_per_m`, with its length written beside it.
void draw_scale_bar(cairo_t* cr, double x, double y, double px_per_m, double max_px);

/// The cells of `grid` as one pixel each: `colour_of(index)` gives the
/// colour of a cell; painted into `axes`, whose data range must be the
/// grid's extent in its own frame (metres from the origin along its rows and
/// columns), north up, without smoothing.
template <class ColourOf>
void draw_cells(cairo_t* cr, const Axes& axes, const mapping::ElevationGrid& grid,
                const ColourOf& colour_of);

/// The grid's extent as axes data ranges: x, y of its corners in the map
/// frame when it is not rotated, else metres in its own frame.
Axes grid_axes(const mapping::GridGeometry& g, double left, double top, double px_per_m);

/// Elevation range over the traversable cells ([0, 0] when there is none).
std::array<float, 2> elevation_range(const mapping::ElevationGrid& grid);

// ---- template definition --------------------------------------------------

void paint_cells(cairo_t* cr, const Axes& axes, int width, int height,
                 const std::vector<std::uint32_t>& rgb);

template <class ColourOf>
void draw_cells(cairo_t* cr, const Axes& axes, const mapping::ElevationGrid& grid,
                const ColourOf& colour_of) {
  const mapping::GridGeometry& g = grid.geometry;
  std::vector<std::uint32_t> rgb(g.cells());
  const auto channel = [](double v) {
    return static_cast<std::uint32_t>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5);
  };
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const Colour col = colour_of(grid.index(c, r));
      // Row 0 of the grid is its lowest y: the image's bottom row.
      rgb[static_cast<std::size_t>(g.height - 1 - r) * static_cast<std::size_t>(g.width) +
          static_cast<std::size_t>(c)] =
          (channel(col.r) << 16U) | (channel(col.g) << 8U) | channel(col.b);
    }
  }
  paint_cells(cr, axes, g.width, g.height, rgb);
}

}  // namespace incline::eval::figure
