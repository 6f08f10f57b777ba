// Point clouds through PCL, kept in this one file: PCL's headers (Boost, VTK)
// are heavy.

#include <filesystem>
#include <fstream>
#include <set>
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
    if (key == "DATA") {
      std::string kind;
      ls >> kind;
      if (kind != "ascii" && kind != "binary" && kind != "binary_compressed") {
        throw MapError(path, "PCD with an unknown DATA kind '" + kind + "'");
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
}

}  // namespace

std::vector<Eigen::Vector3f> read_pcd(const std::filesystem::path& path) {
  check_pcd_header(path);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // our error says what failed
  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (pcl::io::loadPCDFile<pcl::PointXYZ>(path.string(), cloud) < 0) {
    throw MapError(path,
                   "cannot read the PCD point cloud (missing fields x y z, corrupt or truncated)");
  }
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.size());
  for (const pcl::PointXYZ& p : cloud) points.emplace_back(p.x, p.y, p.z);
  return points;
}

}  // namespace incline::mapping::detail
