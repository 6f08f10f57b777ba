#include "incline/mapping/point_source.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include "incline/mapping/octree_io.hpp"

namespace incline::mapping {
namespace detail {
// pcd_source.cpp
std::vector<Eigen::Vector3f> read_pcd(const std::filesystem::path& path);
bool stream_binary_pcd(const std::filesystem::path& path, std::size_t chunk_points,
                       const std::function<void(std::span<const Eigen::Vector3f>)>& consume);
}  // namespace detail
namespace {

namespace fs = std::filesystem;

Eigen::Vector3f to_eigen(const aiVector3D& v) { return {v.x, v.y, v.z}; }

/// Reads `path` with node transforms applied and faces triangulated; throws
/// MapError naming the file when Assimp cannot.
/// A PLY's header must be whole and well formed before Assimp reads it:
/// Debian's Assimp (5.2) loops for ever on one cut before `end_header`, and
/// corrupts its heap on a header with malformed lines (`property float;y`,
/// `elemen! face 0`: ASan stopped inside its PLY reader; both found by the
/// mesh fuzz target). Every line must be `ply` (first), `format`,
/// `comment`, `obj_info`, `element NAME COUNT`, `property TYPE NAME`,
/// `property list TYPE TYPE NAME` (after an element) or `end_header`.
/// Throws MapError naming `path` and the line when it is not.
void check_ply_header(const fs::path& path) {
  constexpr std::size_t kMaxHeader = 1 << 20;  // bytes; real headers are a few hundred
  static const std::set<std::string> kTypes{
      "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t read = 0;
  std::size_t number = 0;
  bool in_element = false;
  while (read < kMaxHeader && std::getline(in, line)) {
    read += line.size() + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1) {
      if (line != "ply") throw MapError(path, "not a PLY file (no 'ply' on its first line)");
      continue;
    }
    if (line == "end_header") return;
    std::istringstream ls(line);
    std::vector<std::string> w;
    for (std::string word; ls >> word;) w.push_back(word);
    const auto is_count = [](const std::string& t) {
      return !t.empty() && t.size() <= 19 &&
             std::all_of(t.begin(), t.end(), [](unsigned char c) { return std::isdigit(c); });
    };
    bool ok = false;
    if (w.empty()) {
      ok = false;
    } else if (w[0] == "comment" || w[0] == "obj_info") {
      ok = true;
    } else if (w[0] == "format") {
      ok = w.size() == 3 &&
           (w[1] == "ascii" || w[1] == "binary_little_endian" || w[1] == "binary_big_endian");
    } else if (w[0] == "element") {
      ok = w.size() == 3 && is_count(w[2]);
      in_element = ok;
    } else if (w[0] == "property" && in_element) {
      ok = (w.size() == 3 && kTypes.count(w[1]) > 0) ||
           (w.size() == 5 && w[1] == "list" && kTypes.count(w[2]) > 0 && kTypes.count(w[3]) > 0);
    }
    if (!ok) {
      std::string shown = line.substr(0, 40);
      for (char& c : shown) {
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
      }
      throw MapError(path, "PLY header line " + std::to_string(number) + " '" + shown +
                               "' is not a PLY header line");
    }
  }
  throw MapError(path, read >= kMaxHeader ? "PLY header longer than 1 MB (no end_header)"
                                          : "truncated PLY header (no end_header)");
}

/// The number lists of a COLLADA file (`<p>`, `<vcount>`, `<h>`,
/// `<int_array>`, `<float_array>`) must hold numbers alone: Debian's Assimp
/// (5.2) reads a list until its end and stops at nothing else, so one byte
/// it cannot parse as a number (0xFF, found by the mesh fuzz target) makes
/// it append zeros without moving on until memory runs out (7 GB and 45 s on
/// the paper world's file; a form feed among the numbers, 16.9 GB and 195
/// s). Between the numbers only XML's whitespace (space, tab, CR, LF):
/// C's isspace() takes the form feed and vertical tab too, which XML does
/// not allow at all. Throws MapError naming `path`, the element and the
/// byte. `text` is the file's content.
void check_collada_number_lists(const fs::path& path, const std::string& text) {
  const auto is_integer_char = [](unsigned char c) {
    return std::isdigit(c) != 0 || c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '-' ||
           c == '+';
  };
  const auto is_float_char = [&](unsigned char c) {
    // Digits, signs, the decimal point and exponent, and the letters of
    // NaN, INF and infinity (which Assimp reads).
    return is_integer_char(c) || std::strchr(".eEnNaAiIfFtTyY", c) != nullptr;
  };
  struct List {
    const char* open;  // the tag's start, up to its name's end
    bool floats;
  };
  for (const List list : {List{"<p", false}, List{"<vcount", false}, List{"<h", false},
                          List{"<int_array", false}, List{"<float_array", true}}) {
    const std::size_t name = std::strlen(list.open);
    for (std::size_t at = text.find(list.open); at != std::string::npos;
         at = text.find(list.open, at + 1)) {
      // The tag itself: `<p>` or `<p attr=...>`, not `<polylist`.
      const char after = at + name < text.size() ? text[at + name] : '\0';
      if (after != '>' && std::isspace(static_cast<unsigned char>(after)) == 0) continue;
      const std::size_t start = text.find('>', at);
      if (start == std::string::npos) break;
      if (text[start - 1] == '/') continue;  // an empty element, `<p/>`
      const std::size_t end = text.find('<', start);
      for (std::size_t k = start + 1; k < std::min(end, text.size()); ++k) {
        const auto c = static_cast<unsigned char>(text[k]);
        if (list.floats ? is_float_char(c) : is_integer_char(c)) continue;
        char byte[8];
        std::snprintf(byte, sizeof byte, "0x%02X", c);
        throw MapError(path, std::string("the COLLADA <") + (list.open + 1) + "> list at byte " +
                                 std::to_string(at) + " holds byte " + byte + " at byte " +
                                 std::to_string(k) + ", not a number");
      }
    }
  }
}

const aiScene* import_scene(Assimp::Importer& importer, const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply") check_ply_header(path);
  // Keep COLLADA's Z-up coordinates instead of Assimp's Y-up convention.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // No aiProcess_Triangulate: on a malformed face it fails an assertion and
  // aborts the process (the mesh fuzz target found it); polygons are split
  // here (fan_triangles).
  constexpr unsigned kSteps = aiProcess_PreTransformVertices | aiProcess_SortByPType;
  const aiScene* scene = nullptr;
  if (ext == ".dae") {
    // Read once: checked, then parsed from memory (the geometry needs no
    // file beside it).
    std::ifstream in(path, std::ios::binary);
    if (!in) throw MapError(path, "cannot open the mesh");
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    check_collada_number_lists(path, text);
    scene = importer.ReadFileFromMemory(text.data(), text.size(), kSteps, "dae");
  } else {
    scene = importer.ReadFile(path.string(), kSteps);
  }
  if (scene == nullptr)
    throw MapError(path, std::string("cannot read the mesh: ") + importer.GetErrorString());
  return scene;
}

/// Throws MapError naming `path` when a face of mesh `m` indexes past its
/// vertices (Assimp passes a PLY's indexes through unchecked).
void check_face(const fs::path& path, unsigned m, unsigned f, const aiFace& face,
                unsigned vertices) {
  for (unsigned k = 0; k < face.mNumIndices; ++k) {
    if (face.mIndices[k] >= vertices) {
      throw MapError(path, "mesh " + std::to_string(m) + " face " + std::to_string(f) +
                               " indexes vertex " + std::to_string(face.mIndices[k]) +
                               " of a mesh with " + std::to_string(vertices) + " vertices");
    }
  }
}

/// The triangles of `face` (indices into the mesh's vertices), checked: a
/// triangle as it is, a polygon as a fan from its first corner (right for
/// the convex quads and polygons exporters write; a concave one is covered
/// past its edges), a line (a, b, b) and a point (a, a, a) when `degenerate`.
template <class Emit>
void fan_triangles(const fs::path& path, unsigned m, unsigned f, const aiFace& face,
                   unsigned vertices, bool degenerate, Emit emit) {
  const unsigned n = face.mNumIndices;
  if (n == 0 || (n < 3 && !degenerate)) return;
  check_face(path, m, f, face, vertices);
  const unsigned* i = face.mIndices;
  if (n < 3) {
    emit(i[0], i[n - 1], i[n - 1]);
    return;
  }
  for (unsigned k = 1; k + 1 < n; ++k) emit(i[0], i[k], i[k + 1]);
}

}  // namespace

/// Everything `scene` (read from `path`) holds: triangles, lines and points
/// as degenerate triangles (a, b, b) and (a, a, a); or, when no mesh of it
/// has a face, its vertices as a point cloud in `cloud`.
void collect_geometry(const fs::path& path, const aiScene* scene, TriangleMesh& mesh,
                      std::vector<Eigen::Vector3f>& cloud) {
  bool faces = false;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    faces = faces || scene->mMeshes[m]->mNumFaces > 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* in = scene->mMeshes[m];
    if (!faces) {
      for (unsigned v = 0; v < in->mNumVertices; ++v) cloud.push_back(to_eigen(in->mVertices[v]));
      continue;
    }
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    for (unsigned v = 0; v < in->mNumVertices; ++v)
      mesh.vertices.push_back(to_eigen(in->mVertices[v]));
    for (unsigned f = 0; f < in->mNumFaces; ++f) {
      fan_triangles(path, m, f, in->mFaces[f], in->mNumVertices, true,
                    [&](unsigned a, unsigned b, unsigned c) {
                      mesh.triangles.emplace_back(base + a, base + b, base + c);
                    });
    }
    if (in->mNumFaces == 0) {  // a bare cloud beside meshes: its points as points
      for (unsigned v = 0; v < in->mNumVertices; ++v)
        mesh.triangles.emplace_back(base + v, base + v, base + v);
    }
  }
}

TriangleMesh load_mesh(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MapError(path, "file not found");
  Assimp::Importer importer;
  const aiScene* scene = import_scene(importer, path);
  TriangleMesh out;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    const auto base = static_cast<std::uint32_t>(out.vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v)
      out.vertices.push_back(to_eigen(mesh->mVertices[v]));
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      fan_triangles(path, m, f, mesh->mFaces[f], mesh->mNumVertices, false,
                    [&](unsigned a, unsigned b, unsigned c) {
                      out.triangles.emplace_back(base + a, base + b, base + c);
                    });
    }
  }
  if (out.triangles.empty()) throw MapError(path, "the file holds no triangles");
  return out;
}

OccupiedVoxels voxelise_file(const fs::path& path, double resolution_m) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MapError(path, "file not found");
  if (!plausible_resolution(resolution_m))
    throw MapError(path, "the resolution must be in [0.001, 100] m");
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") {
    try {
      // A binary PCD is read a million points at a time (a 10^8-point cloud
      // never sits in memory); ascii and compressed ones go through PCL.
      PointVoxeliser voxeliser(resolution_m);
      const auto add = [&](std::span<const Eigen::Vector3f> chunk) { voxeliser.add(chunk); };
      if (!detail::stream_binary_pcd(path, std::size_t{1} << 20U, add)) {
        voxeliser.add(detail::read_pcd(path));
      }
      return voxeliser.finish();
    } catch (const std::invalid_argument&) {
      throw MapError(path, "the point cloud has no finite points");
    }
  }
  if (ext != ".dae" && ext != ".obj" && ext != ".stl" && ext != ".ply") {
    throw MapError(path, "unsupported input type '" + ext +
                             "' (point clouds: .pcd; meshes or clouds: .dae .obj .stl .ply)");
  }
  TriangleMesh mesh;
  std::vector<Eigen::Vector3f> cloud;
  {
    Assimp::Importer importer;
    collect_geometry(path, import_scene(importer, path), mesh, cloud);
  }
  try {
    if (!cloud.empty()) return voxelise_points(cloud, resolution_m);
    if (!mesh.triangles.empty()) return voxelise_mesh(mesh, resolution_m);
  } catch (const std::invalid_argument& e) {
    throw MapError(path, std::string("cannot voxelise: ") + e.what());
  }
  throw MapError(path, "the file holds no geometry");
}

void save_mesh_ply(const TriangleMesh& mesh, const fs::path& path) {
  if (mesh.triangles.empty()) throw MapError(path, "the mesh has no triangle");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw MapError(path, "cannot open for writing");
  out << "ply\nformat binary_little_endian 1.0\ncomment written by incline\n"
      << "element vertex " << mesh.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << mesh.triangles.size()
      << "\nproperty list uchar uint vertex_indices\nend_header\n";
  static_assert(std::endian::native == std::endian::little, "PLY is written little-endian");
  for (const Eigen::Vector3f& v : mesh.vertices) {
    out.write(reinterpret_cast<const char*>(v.data()), 3 * sizeof(float));
  }
  for (const auto& t : mesh.triangles) {
    const char three = 3;
    out.write(&three, 1);
    out.write(reinterpret_cast<const char*>(t.data()), 3 * sizeof(std::uint32_t));
  }
  out.flush();
  if (!out) throw MapError(path, "write failed (disk full?)");
}

}  // namespace incline::mapping
