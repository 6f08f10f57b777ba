#pragma once
/// \file
/// Maps as pictures: elevation as a colour map with a legend and a scale bar,
/// obstacles in black, unknown cells in grey.

#include <filesystem>

#include "incline/mapping/map.hpp"

namespace incline::mapping {

/// Options of `render_map`.
struct RenderOptions {
  int pixels_per_cell{2};  ///< 1..16
};

/// Writes `grid` as a PNG: traversable cells coloured by elevation (blue low,
/// yellow high), obstacles black, unknown grey, a colour bar with the
/// elevation range in metres and a scale bar. Throws MapError when the file
/// cannot be written.
void render_map(const ElevationGrid& grid, const std::filesystem::path& png_path,
                const RenderOptions& options = {});

}  // namespace incline::mapping
