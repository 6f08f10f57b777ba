#include "incline/mapping/octree_io.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

namespace incline::mapping {
namespace {

namespace fs = std::filesystem;

constexpr int kTreeDepth = 16;

std::string read_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MapError(path, "file not found");
  if (fs::is_directory(path, ec)) throw MapError(path, "is a directory, not a map file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MapError(path, "cannot open for reading");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw MapError(path, "read error");
  return std::move(buf).str();
}

struct Header {
  bool binary{false};
  std::string id;
  long long size{-1};
  double resolution{0.0};
  std::size_t data_offset{0};
};

/// Parses OctoMap's text header ("# Octomap OcTree [binary ]file", then
/// `id`, `size`, `res` lines in any order, comments, and `data`).
Header parse_header(const fs::path& path, const std::string& bytes) {
  Header h;
  std::size_t pos = 0;
  auto next_line = [&](std::string& line) {
    if (pos >= bytes.size()) return false;
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    line = bytes.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = eol + 1;
    return true;
  };
  std::string line;
  if (!next_line(line)) throw MapError(path, "empty file, not an OctoMap");
  if (line.rfind("# Octomap OcTree binary file", 0) == 0) {
    h.binary = true;
  } else if (line.rfind("# Octomap OcTree file", 0) != 0) {
    throw MapError(path,
                   "not an OctoMap file (its first line is not '# Octomap OcTree file' or "
                   "'# Octomap OcTree binary file')");
  }
  bool have_data = false;
  while (next_line(line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "data") {
      have_data = true;
      break;
    }
    if (key == "id") {
      ls >> h.id;
    } else if (key == "size") {
      if (!(ls >> h.size) || h.size < 0) throw MapError(path, "corrupt header: bad 'size' line");
    } else if (key == "res") {
      if (!(ls >> h.resolution) || !std::isfinite(h.resolution) || h.resolution <= 0.0) {
        throw MapError(path, "corrupt header: bad 'res' line");
      }
      if (!plausible_resolution(h.resolution)) {
        throw MapError(path, "corrupt header: " + implausible_resolution(h.resolution));
      }
    } else {
      throw MapError(path, "corrupt header: unexpected line '" + line.substr(0, 40) + "'");
    }
  }
  if (!have_data) throw MapError(path, "truncated: the header has no 'data' line");
  if (h.id.empty()) throw MapError(path, "corrupt header: no 'id' line");
  if (h.id != "OcTree") {
    throw MapError(path,
                   "holds a '" + h.id + "', not an OcTree (only occupancy OcTrees are supported)");
  }
  if (h.resolution <= 0.0) throw MapError(path, "corrupt header: no 'res' line");
  if (h.size < 0) throw MapError(path, "corrupt header: no 'size' line");
  if (h.size == 0) throw MapError(path, "empty tree: it holds no nodes");
  h.data_offset = pos;
  return h;
}

/// Walks the node stream exactly as OctoMap will read it, with bounds and
/// depth checks, and returns the number of nodes. OctoMap's own readers
/// trust the stream: on a truncated file they recurse on garbage.
class NodeWalker {
 public:
  NodeWalker(const fs::path& path, const std::string& bytes, std::size_t offset)
      : path_(path), bytes_(bytes), pos_(offset) {}

  long long walk_full(int depth) {  // .ot: float log-odds, then a child bitmask
    take(sizeof(float) + 1, depth);
    float value = 0.0F;
    std::memcpy(&value, &bytes_[pos_ - 5], sizeof(float));
    if (!std::isfinite(value)) corrupt("non-finite occupancy value");
    const auto children = static_cast<unsigned char>(bytes_[pos_ - 1]);
    long long n = 1;
    if (children != 0 && depth >= kTreeDepth) corrupt("a leaf at the deepest level has children");
    for (int i = 0; i < 8; ++i) {
      if ((children >> i) & 1U) n += walk_full(depth + 1);
    }
    return n;
  }

  long long walk_binary(int depth) {  // .bt: two bytes, 2 bits per child
    take(2, depth);
    const auto lo = static_cast<unsigned char>(bytes_[pos_ - 2]);
    const auto hi = static_cast<unsigned char>(bytes_[pos_ - 1]);
    long long n = 1;
    std::vector<int> inner;
    for (int i = 0; i < 8; ++i) {
      const unsigned bits = ((i < 4 ? lo : hi) >> (2 * (i % 4))) & 3U;
      if (bits == 0U) continue;
      ++n;
      if (bits == 3U) {
        if (depth + 1 >= kTreeDepth) corrupt("an inner node below the deepest level");
        inner.push_back(i);
      }
    }
    for (std::size_t k = 0; k < inner.size(); ++k) n += walk_binary(depth + 1) - 1;
    return n;
  }

 private:
  void take(std::size_t count, int depth) {
    if (depth > kTreeDepth) corrupt("tree deeper than 16 levels");
    if (pos_ + count > bytes_.size()) {
      throw MapError(path_, "truncated: the node data ends early (at byte " +
                                std::to_string(bytes_.size()) + ")");
    }
    pos_ += count;
  }
  [[noreturn]] void corrupt(const std::string& why) const {
    throw MapError(path_, "corrupt node data at byte " + std::to_string(pos_) + ": " + why);
  }

  const fs::path& path_;
  const std::string& bytes_;
  std::size_t pos_;
};

/// Points std::cerr at nothing while in scope. Map loading is not a hot path
/// and runs before any worker threads print.
class CerrSilencer {
 public:
  CerrSilencer() : saved_(std::cerr.rdbuf(nullptr)) {}
  ~CerrSilencer() { std::cerr.rdbuf(saved_); }
  CerrSilencer(const CerrSilencer&) = delete;
  CerrSilencer& operator=(const CerrSilencer&) = delete;

 private:
  std::streambuf* saved_;
};

std::unique_ptr<octomap::OcTree> load_octomap_file(const fs::path& path) {
  const std::string bytes = read_file(path);
  const Header h = parse_header(path, bytes);
  NodeWalker walker(path, bytes, h.data_offset);
  const long long nodes = h.binary ? walker.walk_binary(0) : walker.walk_full(0);
  // Both formats: OctoMap's binary reader would say so only on stderr.
  if (nodes != h.size) {
    throw MapError(path, "corrupt: the header says " + std::to_string(h.size) +
                             " nodes, the data holds " + std::to_string(nodes));
  }
  std::istringstream in(bytes);
  // OctoMap's readers chat on std::cerr ("Reading octree type ..."); the data
  // is already checked, so silence them for the read.
  const CerrSilencer quiet;
  if (h.binary) {
    auto tree = std::make_unique<octomap::OcTree>(h.resolution);
    if (!tree->readBinary(in)) throw MapError(path, "OctoMap could not read the binary tree");
    return tree;
  }
  std::unique_ptr<octomap::AbstractOcTree> abstract(octomap::AbstractOcTree::read(in));
  auto* tree = dynamic_cast<octomap::OcTree*>(abstract.get());
  if (tree == nullptr) throw MapError(path, "OctoMap could not read the tree");
  abstract.release();
  return std::unique_ptr<octomap::OcTree>(tree);
}

}  // namespace

fs::path octomap_path_from_yaml(const fs::path& yaml_path) {
  const std::string text = read_file(yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw MapError(yaml_path, std::string("invalid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw MapError(yaml_path, "not a map YAML (expected key: value pairs)");
  const YAML::Node file = root["octomap_file"];
  if (!file) throw MapError(yaml_path, "missing key 'octomap_file'");
  std::string name;
  try {
    name = file.as<std::string>();
  } catch (const YAML::Exception&) {
    throw MapError(yaml_path, "key 'octomap_file' must be a file name");
  }
  if (name.empty()) throw MapError(yaml_path, "key 'octomap_file' is empty");
  fs::path p(name);
  return p.is_absolute() ? p : yaml_path.parent_path() / p;
}

std::unique_ptr<octomap::OcTree> load_octree(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".yaml" || ext == ".yml") {
    const fs::path octo = octomap_path_from_yaml(path);
    std::error_code ec;
    if (!fs::exists(octo, ec)) {
      throw MapError(path, "its octomap_file '" + octo.string() + "' does not exist");
    }
    return load_octomap_file(octo);
  }
  return load_octomap_file(path);
}

}  // namespace incline::mapping
