#include "incline/eval/render.hpp"

#include <algorithm>
#include <cmath>

#include "figure.hpp"

namespace incline::eval {
namespace {

using figure::Colour;

constexpr double kLeft = 78.0;  // room for the y tick labels and axis label
constexpr double kTop = 24.0;
constexpr double kBottom = 80.0;  // x ticks, x label, scale bar
constexpr double kPanel = 190.0;  // colour bar and legend on the right

}  // namespace

void render_map(const mapping::ElevationGrid& grid, const std::filesystem::path& png_path,
                const RenderOptions& options) {
  const mapping::GridGeometry& g = grid.geometry;
  const int s = std::clamp(options.pixels_per_cell, 1, 16);
  const double px_per_m = s / g.resolution_m;
  const figure::Axes axes = figure::grid_axes(g, kLeft, kTop, px_per_m);
  const int width = static_cast<int>(std::ceil(kLeft + axes.width + kPanel));
  const int height = static_cast<int>(std::ceil(std::max(kTop + axes.height + kBottom, 320.0)));
  figure::Page page(width, height);
  cairo_t* cr = page.cr();
  const auto [zmin, zmax] = figure::elevation_range(grid);
  const double span = std::max(1e-6, static_cast<double>(zmax - zmin));
  figure::draw_cells(cr, axes, grid, [&](std::size_t i) {
    if (grid.occupancy[i] >= 50) return figure::kBlack;
    if (grid.traversable(i)) return figure::viridis((grid.elevation_m[i] - zmin) / span);
    return figure::kGrey;
  });
  const bool rotated = g.origin_yaw_rad != 0.0;
  figure::draw_axes(cr, axes, rotated ? "along the grid's rows, m" : "x, m",
                    rotated ? "along its columns, m" : "y, m");
  figure::draw_scale_bar(cr, kLeft, kTop + axes.height + 56, px_per_m, axes.width / 3);
  const double bx = kLeft + axes.width + 24;
  figure::draw_colour_bar(cr, bx, kTop + 24, 22, 170, zmin, zmax, "elevation, m");
  figure::draw_legend(cr, bx, kTop + 216,
                      {{"obstacle", figure::kBlack, true}, {"unknown", figure::kGrey, true}});
  page.save(png_path);
}

void render_comparison(const mapping::ElevationGrid& built, const mapping::ElevationGrid& reference,
                       const std::filesystem::path& png_path,
                       const mapping::CompareOptions& options) {
  const mapping::GridGeometry& g = reference.geometry;
  const mapping::CellComparison cmp = mapping::compare_cells(built, reference, options);
  const double px_per_m = 2.0 / g.resolution_m;
  const figure::Axes axes = figure::grid_axes(g, kLeft, kTop, px_per_m);
  const int width = static_cast<int>(std::ceil(kLeft + axes.width + kPanel));
  const int height = static_cast<int>(std::ceil(std::max(kTop + axes.height + kBottom, 220.0)));
  figure::Page page(width, height);
  cairo_t* cr = page.cr();
  const Colour both_free{0.88, 0.88, 0.88};
  figure::draw_cells(cr, axes, reference, [&](std::size_t i) {
    Colour c{1.0, 1.0, 1.0};
    switch (cmp.cells[i]) {
      case mapping::CellAgreement::kBothFree:
        c = both_free;
        break;
      case mapping::CellAgreement::kBothOccupied:
        c = figure::kGreen;
        break;
      case mapping::CellAgreement::kOnlyReference:
        c = figure::kRed;
        break;
      case mapping::CellAgreement::kOnlyBuilt:
        c = figure::kBlue;
        break;
      case mapping::CellAgreement::kNeither:
        break;
    }
    if (cmp.left_out[i]) c = {c.r / 2 + 0.25, c.g / 2 + 0.25, c.b / 2 + 0.25};  // dimmed
    return c;
  });
  const bool rotated = g.origin_yaw_rad != 0.0;
  figure::draw_axes(cr, axes, rotated ? "along the grid's rows, m" : "x, m",
                    rotated ? "along its columns, m" : "y, m");
  figure::draw_scale_bar(cr, kLeft, kTop + axes.height + 56, px_per_m, axes.width / 3);
  figure::draw_legend(cr, kLeft + axes.width + 20, kTop,
                      {{"occupied in both", figure::kGreen, true},
                       {"reference only", figure::kRed, true},
                       {"built only", figure::kBlue, true},
                       {"traversable in both", both_free, true}});
  page.save(png_path);
}

}  // namespace incline::eval
