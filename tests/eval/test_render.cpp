// Pictures of maps (eval/render.hpp): a PNG of the right size, and a clear
// error for a file that cannot be written.

#include "incline/eval/render.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "incline/mapping/octree_io.hpp"

namespace incline::eval {
namespace fs = std::filesystem;
namespace {

TEST(RenderMap, WritesAPngOfTheMapPlusLegend) {
  mapping::ElevationGrid g;
  g.geometry = mapping::GridGeometry{0.1, 0.0, 0.0, 0.0, 50, 40};
  g.elevation_m.assign(g.geometry.cells(), 0.0F);
  g.occupancy.assign(g.geometry.cells(), mapping::kFree);
  for (int c = 0; c < 50; ++c) g.elevation_m[g.index(c, 7)] = 0.02F * static_cast<float>(c);
  g.occupancy[g.index(3, 3)] = mapping::kOccupied;
  g.occupancy[g.index(4, 3)] = mapping::kUnknown;
  const fs::path png =
      fs::temp_directory_path() / ("incline_render_" + std::to_string(::getpid()) + ".png");
  RenderOptions options;
  options.pixels_per_cell = 3;
  render_map(g, png, options);
  std::ifstream in(png, std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_GT(bytes.size(), 33U);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(bytes[at])) << 24U) |
           (static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 1])) << 16U) |
           (static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 2])) << 8U) |
           static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 3]));
  };
  EXPECT_GT(be32(16), 150U);  // width: map plus legend panel
  EXPECT_GE(be32(20), 300U);  // height
  fs::remove(png);
  EXPECT_THROW(render_map(g, "/nonexistent-dir/x.png"), mapping::MapError);
}

}  // namespace
}  // namespace incline::eval
