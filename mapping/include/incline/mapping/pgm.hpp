#pragma once
/// \file
/// Netpbm greyscale images (PGM, binary P5 and ASCII P2, 8 or 16 bits), the
/// image format of the extended_map_server maps.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace incline::mapping {

/// A greyscale image, row 0 at the top as stored in the file.
struct GrayImage {
  int width{0};
  int height{0};
  int max_value{255};                 ///< 1..65535
  std::vector<std::uint16_t> pixels;  ///< row-major, `width * height`

  [[nodiscard]] std::uint16_t at(int col, int row) const {
    return pixels[static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                  static_cast<std::size_t>(col)];
  }
};

/// Reads a PGM. Throws MapError naming the file when it is missing, not a
/// PGM, truncated, or has a value above its declared maximum.
GrayImage read_pgm(const std::filesystem::path& path);

/// Writes `image` as binary PGM (P5). Throws MapError when it cannot.
void write_pgm(const std::filesystem::path& path, const GrayImage& image);

}  // namespace incline::mapping
