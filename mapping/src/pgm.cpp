#include "incline/mapping/pgm.hpp"

#include <cctype>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "incline/mapping/octree_io.hpp"

namespace incline::mapping {
namespace {

namespace fs = std::filesystem;

/// Reads the next header integer, skipping whitespace and # comments.
bool next_int(const std::string& bytes, std::size_t& pos, long long& value) {
  while (pos < bytes.size()) {
    const auto c = static_cast<unsigned char>(bytes[pos]);
    if (c == '#') {
      while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    } else if (std::isspace(c) != 0) {
      ++pos;
    } else {
      break;
    }
  }
  if (pos >= bytes.size() || std::isdigit(static_cast<unsigned char>(bytes[pos])) == 0)
    return false;
  value = 0;
  while (pos < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[pos])) != 0) {
    value = value * 10 + (bytes[pos] - '0');
    if (value > std::numeric_limits<int>::max()) return false;
    ++pos;
  }
  return true;
}

}  // namespace

GrayImage read_pgm(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MapError(path, "file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MapError(path, "cannot open for reading");
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2')) {
    throw MapError(path, "not a PGM image (expected the magic number P5 or P2)");
  }
  const bool ascii = bytes[1] == '2';
  std::size_t pos = 2;
  long long w = 0;
  long long h = 0;
  long long maxv = 0;
  if (!next_int(bytes, pos, w) || !next_int(bytes, pos, h) || !next_int(bytes, pos, maxv)) {
    throw MapError(path, "corrupt PGM header (width, height, maximum value)");
  }
  if (w <= 0 || h <= 0 || w * h > (1LL << 31)) throw MapError(path, "PGM with a bad size");
  if (maxv <= 0 || maxv > 65535) throw MapError(path, "PGM maximum value outside 1..65535");
  GrayImage img{static_cast<int>(w), static_cast<int>(h), static_cast<int>(maxv), {}};
  const std::size_t n = static_cast<std::size_t>(w * h);
  // The header's size against what the file can hold, before the pixels are
  // allocated (a 21-byte header once asked for 4 GB): binary pixels are 1 or
  // 2 bytes after one whitespace byte, ascii ones at least a digit and a
  // separator.
  const std::size_t bpp = maxv > 255 ? 2 : 1;
  const std::size_t body = bytes.size() > pos ? bytes.size() - pos : 0;
  const std::size_t room = ascii ? (body + 1) / 2 : (body > 0 ? (body - 1) / bpp : 0);
  if (n > room) {
    throw MapError(path, "truncated PGM: the header says " + std::to_string(w) + " x " +
                             std::to_string(h) + " pixels, the file holds at most " +
                             std::to_string(room));
  }
  img.pixels.resize(n);
  if (ascii) {
    for (std::size_t i = 0; i < n; ++i) {
      long long v = 0;
      if (!next_int(bytes, pos, v))
        throw MapError(path, "truncated PGM: fewer pixels than its size");
      if (v > maxv) throw MapError(path, "PGM pixel above the maximum value");
      img.pixels[i] = static_cast<std::uint16_t>(v);
    }
    return img;
  }
  ++pos;  // exactly one whitespace byte ends a binary header
  if (bytes.size() < pos + n * bpp)
    throw MapError(path, "truncated PGM: fewer pixels than its size");
  for (std::size_t i = 0; i < n; ++i) {
    const auto hi = static_cast<unsigned char>(bytes[pos + i * bpp]);
    const unsigned v =
        bpp == 1 ? hi : (hi << 8U) | static_cast<unsigned char>(bytes[pos + i * 2 + 1]);
    if (v > static_cast<unsigned>(maxv)) throw MapError(path, "PGM pixel above the maximum value");
    img.pixels[i] = static_cast<std::uint16_t>(v);
  }
  return img;
}

void write_pgm(const fs::path& path, const GrayImage& image) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw MapError(path, "cannot open for writing");
  out << "P5\n" << image.width << " " << image.height << "\n" << image.max_value << "\n";
  for (const std::uint16_t v : image.pixels) {
    if (image.max_value > 255) out.put(static_cast<char>(v >> 8U));
    out.put(static_cast<char>(v & 0xFFU));
  }
  if (!out) throw MapError(path, "write failed");
}

}  // namespace incline::mapping
