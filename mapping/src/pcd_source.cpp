// Point clouds through PCL, kept in this one file: PCL's headers (Boost, VTK)
// are heavy.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <Eigen/Core>

#include "incline/mapping/octree_io.hpp"

namespace incline::mapping::detail {

namespace {

/// Checks the PCD header before PCL sees the file: PCL's reader crashes on
/// some files that are not PCD at all.
void check_pcd_header(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MapError(path, "cannot open for reading");
  static const std::set<std::string> kKeys{"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                           "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  std::set<std::string> seen;
  std::set<std::string> fields;
  std::vector<std::uint64_t> sizes;
  std::vector<std::uint64_t> counts;
  std::uint64_t points = 0;
  std::string data;
  std::string line;
  int lines = 0;
  while (std::getline(in, line) && ++lines < 64) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (kKeys.count(key) == 0) {
      std::string shown = line.substr(0, 40);
      for (char& c : shown) {
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
      }
      throw MapError(path, "not a PCD file (unexpected header line '" + shown + "')");
    }
    seen.insert(key);
    if (key == "FIELDS") {
      for (std::string f; ls >> f;) fields.insert(f);
    }
    if (key == "SIZE" || key == "COUNT") {
      for (std::uint64_t v = 0; ls >> v;) (key == "SIZE" ? sizes : counts).push_back(v);
    }
    if (key == "POINTS" && !(ls >> points)) throw MapError(path, "PCD with a bad POINTS line");
    if (key == "DATA") {
      ls >> data;
      if (data != "ascii" && data != "binary" && data != "binary_compressed") {
        throw MapError(path, "PCD with an unknown DATA kind '" + data + "'");
      }
      break;
    }
  }
  for (const char* k : {"FIELDS", "POINTS", "DATA"}) {
    if (seen.count(k) == 0) throw MapError(path, std::string("not a PCD file (no ") + k + " line)");
  }
  if (fields.count("x") == 0 || fields.count("y") == 0 || fields.count("z") == 0) {
    throw MapError(path, "PCD without x, y and z fields");
  }
  if (points == 0) throw MapError(path, "the PCD holds no points (POINTS 0)");
  // What the body can hold, before PCL sizes its buffers by the header: a
  // header that lies must not make the reader ask for gigabytes.
  const std::streamoff body_start = in.tellg();
  in.seekg(0, std::ios::end);
  const auto body =
      static_cast<std::uint64_t>(std::max<std::streamoff>(0, in.tellg() - body_start));
  const auto claim = [&](const std::string& what) {
    return MapError(path, "the header says " + std::to_string(points) + " points, but " + what);
  };
  if (data == "ascii" && points > body / 2) {  // a point is at least "0\n" per line
    throw claim("the file's " + std::to_string(body) + " bytes of rows cannot hold them");
  }
  if (data == "ascii") {
    // PCL's header reader matches keys by their first letters and goes on
    // reading them among the rows: a row "POINTS 200000000" after DATA made
    // it size a 2.4 GB buffer from a 168-byte file, and "POINTS993 -8.4"
    // threw std::length_error out of it (the cloud fuzz target found both).
    static constexpr std::array<const char*, 11> kPclKeys{
        "VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE", "COUNT",
        "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    in.clear();
    in.seekg(body_start);
    std::size_t row = 0;
    for (std::string text; std::getline(in, text);) {
      ++row;
      std::istringstream rs(text);
      std::string first;
      rs >> first;
      for (const char* key : kPclKeys) {
        if (first.rfind(key, 0) == 0) {
          throw MapError(path, "row " + std::to_string(row) + " of the ascii data starts with '" +
                                   first.substr(0, 20) + "', a header key (PCL would read it " +
                                   "as one)");
        }
      }
    }
  }
  if (data == "binary_compressed") {
    std::uint64_t stride = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i)
      stride += sizes[i] * (i < counts.size() ? counts[i] : 1);
    std::uint32_t packed[2] = {0, 0};  // compressed size, uncompressed size
    in.seekg(body_start);
    if (body < sizeof packed || !in.read(reinterpret_cast<char*>(packed), sizeof packed)) {
      throw claim("the compressed body is missing");
    }
    if (packed[0] > body - sizeof packed) {
      throw claim("the body says " + std::to_string(packed[0]) + " compressed bytes and the file " +
                  "holds " + std::to_string(body - sizeof packed));
    }
    // LZF turns at most 3 bytes into 264: nothing decompresses to more than
    // about 90 times its size.
    constexpr std::uint64_t kLzfRatio = 100;
    if (stride == 0 || points > (kLzfRatio * packed[0] + 1024) / stride ||
        packed[1] > kLzfRatio * packed[0] + 1024) {
      throw claim(std::to_string(packed[0]) + " compressed bytes cannot hold them");
    }
  }
}

}  // namespace

bool stream_binary_pcd(const std::filesystem::path& path, std::size_t chunk_points,
                       const std::function<void(std::span<const Eigen::Vector3f>)>& consume) {
  check_pcd_header(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MapError(path, "cannot open for reading");
  std::vector<std::string> fields;
  std::vector<int> sizes;
  std::vector<char> types;
  std::vector<int> counts;
  std::uint64_t points = 0;
  std::string kind;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "FIELDS") {
      for (std::string f; ls >> f;) fields.push_back(f);
    } else if (key == "SIZE") {
      for (int v = 0; ls >> v;) sizes.push_back(v);
    } else if (key == "TYPE") {
      for (char c = 0; ls >> c;) types.push_back(c);
    } else if (key == "COUNT") {
      for (int v = 0; ls >> v;) counts.push_back(v);
    } else if (key == "POINTS") {
      ls >> points;
    } else if (key == "DATA") {
      ls >> kind;
      break;
    }
  }
  if (kind != "binary") return false;  // ascii and compressed: PCL reads them
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size()) {
    throw MapError(path, "PCD header: FIELDS, SIZE, TYPE and COUNT differ in length");
  }
  std::size_t stride = 0;
  int offset[3] = {-1, -1, -1};
  bool wide[3] = {false, false, false};
  for (std::size_t f = 0; f < fields.size(); ++f) {
    if (sizes[f] <= 0 || counts[f] <= 0 || sizes[f] > 8 || counts[f] > 4096) {
      throw MapError(path, "PCD header: field '" + fields[f] + "' has a bad SIZE or COUNT");
    }
    for (int a = 0; a < 3; ++a) {
      if (fields[f] != std::string(1, static_cast<char>('x' + a))) continue;
      if (types[f] != 'F' || (sizes[f] != 4 && sizes[f] != 8) || counts[f] != 1) return false;
      offset[a] = static_cast<int>(stride);
      wide[a] = sizes[f] == 8;
    }
    stride += static_cast<std::size_t>(sizes[f]) * static_cast<std::size_t>(counts[f]);
  }
  if (offset[0] < 0 || offset[1] < 0 || offset[2] < 0) {
    throw MapError(path, "PCD without x, y and z fields");
  }
  const std::streamoff data_start = in.tellg();
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(path, ec);
  if (ec || data_start < 0) throw MapError(path, "cannot read the PCD's size");
  const std::uint64_t have = file_bytes - static_cast<std::uint64_t>(data_start);
  if (points > have / stride) {
    throw MapError(path, "truncated: the header says " + std::to_string(points) + " points of " +
                             std::to_string(stride) + " bytes, the data holds " +
                             std::to_string(have) + " bytes");
  }
  std::vector<char> raw(chunk_points * stride);
  std::vector<Eigen::Vector3f> out;
  out.reserve(chunk_points);
  for (std::uint64_t done = 0; done < points;) {
    const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(chunk_points, points - done));
    in.read(raw.data(), static_cast<std::streamsize>(n * stride));
    if (!in) throw MapError(path, "read failed after " + std::to_string(done) + " points");
    out.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const char* rec = raw.data() + i * stride;
      float xyz[3];
      for (int a = 0; a < 3; ++a) {
        if (wide[a]) {
          double v = 0.0;
          std::memcpy(&v, rec + offset[a], sizeof v);
          xyz[a] = static_cast<float>(v);
        } else {
          std::memcpy(&xyz[a], rec + offset[a], sizeof(float));
        }
      }
      out.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    consume(out);
    done += n;
  }
  return true;
}

std::vector<Eigen::Vector3f> read_pcd(const std::filesystem::path& path) {
  check_pcd_header(path);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // our error says what failed
  pcl::PointCloud<pcl::PointXYZ> cloud;
  int read = -1;
  try {
    read = pcl::io::loadPCDFile<pcl::PointXYZ>(path.string(), cloud);
  } catch (const std::exception& e) {  // std::length_error, std::bad_alloc from its buffers
    throw MapError(path, std::string("PCL could not read the PCD point cloud: ") + e.what());
  }
  if (read < 0) {
    throw MapError(path,
                   "cannot read the PCD point cloud (missing fields x y z, corrupt or truncated)");
  }
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.size());
  for (const pcl::PointXYZ& p : cloud) points.emplace_back(p.x, p.y, p.z);
  return points;
}

}  // namespace incline::mapping::detail
