#pragma once
/// \file
/// Maps as pictures: the elevation as colours with a colour bar, obstacles
/// black, unknown grey, axes in metres and a scale bar; and the comparison of
/// a built map with a reference (`incline map render`, `incline map compare
/// --png`, Python's `Map.render`).

#include <filesystem>

#include "incline/mapping/map.hpp"
#include "incline/mapping/map_compare.hpp"

namespace incline::eval {

/// Options of `render_map`.
struct RenderOptions {
  int pixels_per_cell{2};  ///< 1..16
};

/// Writes `grid` as a PNG: traversable cells coloured by elevation (blue low,
/// yellow high), obstacles black, unknown grey, north up, with x and y axes
/// in metres, an elevation colour bar, a legend and a scale bar. Throws
/// mapping::MapError when the file cannot be written.
void render_map(const mapping::ElevationGrid& grid, const std::filesystem::path& png_path,
                const RenderOptions& options = {});

/// A picture of mapping::compare_cells, two pixels per reference cell (north
/// up): light grey traversable in both, green occupied in both (within one
/// cell), red occupied only in the reference, blue only in `built`, the
/// left-out border frame dimmed; axes in metres and a legend. Throws
/// mapping::MapError when the PNG cannot be written.
void render_comparison(const mapping::ElevationGrid& built, const mapping::ElevationGrid& reference,
                       const std::filesystem::path& png_path,
                       const mapping::CompareOptions& options = {});

}  // namespace incline::eval
