#include "incline/mapping/point_source.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <fstream>

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include "incline/mapping/octree_io.hpp"

namespace incline::mapping {
namespace detail {
std::vector<Eigen::Vector3f> read_pcd(const std::filesystem::path& path);  // pcd_source.cpp
}  // namespace detail
namespace {

namespace fs = std::filesystem;

Eigen::Vector3f to_eigen(const aiVector3D& v) { return {v.x, v.y, v.z}; }

/// A barycentric grid over triangle (a, b, c), `n` steps along each edge.
void sample_triangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                     double spacing, std::vector<Eigen::Vector3f>& out) {
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n - i; ++j) {
      const float u = static_cast<float>(i) / static_cast<float>(n);
      const float v = static_cast<float>(j) / static_cast<float>(n);
      out.push_back(a + u * (b - a) + v * (c - a));
    }
  }
}

/// Reads `path` with node transforms applied and faces triangulated; throws
/// MapError naming the file when Assimp cannot.
const aiScene* import_scene(Assimp::Importer& importer, const fs::path& path) {
  // Keep COLLADA's Z-up coordinates instead of Assimp's Y-up convention.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_PreTransformVertices |
                                           aiProcess_SortByPType);
  if (scene == nullptr)
    throw MapError(path, std::string("cannot read the mesh: ") + importer.GetErrorString());
  return scene;
}

}  // namespace

std::vector<Eigen::Vector3f> sample_mesh(const fs::path& path, double spacing_m) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MapError(path, "file not found");
  if (!(spacing_m > 0.0)) throw MapError(path, "sampling spacing must be > 0");
  Assimp::Importer importer;
  const aiScene* scene = import_scene(importer, path);
  std::vector<Eigen::Vector3f> points;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices == 3) {
        sample_triangle(to_eigen(mesh->mVertices[face.mIndices[0]]),
                        to_eigen(mesh->mVertices[face.mIndices[1]]),
                        to_eigen(mesh->mVertices[face.mIndices[2]]), spacing_m, points);
      } else if (face.mNumIndices == 2) {
        const Eigen::Vector3f a = to_eigen(mesh->mVertices[face.mIndices[0]]);
        const Eigen::Vector3f b = to_eigen(mesh->mVertices[face.mIndices[1]]);
        sample_triangle(a, b, b, spacing_m, points);
      } else if (face.mNumIndices == 1) {
        points.push_back(to_eigen(mesh->mVertices[face.mIndices[0]]));
      }
    }
    if (mesh->mNumFaces == 0) {  // a bare point cloud
      for (unsigned v = 0; v < mesh->mNumVertices; ++v)
        points.push_back(to_eigen(mesh->mVertices[v]));
    }
  }
  if (points.empty()) throw MapError(path, "the file holds no geometry");
  return points;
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
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      out.triangles.emplace_back(base + face.mIndices[0], base + face.mIndices[1],
                                 base + face.mIndices[2]);
    }
  }
  if (out.triangles.empty()) throw MapError(path, "the file holds no triangles");
  return out;
}

std::vector<Eigen::Vector3f> load_points(const fs::path& path, double resolution_m) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".dae" || ext == ".obj" || ext == ".stl" || ext == ".ply") {
    return sample_mesh(path, resolution_m / 3.0);
  }
  if (ext == ".pcd") {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw MapError(path, "file not found");
    auto points = detail::read_pcd(path);
    if (std::none_of(points.begin(), points.end(),
                     [](const Eigen::Vector3f& p) { return p.allFinite(); })) {
      throw MapError(path, "the point cloud has no finite points");
    }
    return points;
  }
  throw MapError(path, "unsupported input type '" + ext +
                           "' (point clouds: .pcd; meshes or clouds: .dae .obj .stl .ply)");
}

std::vector<Eigen::Vector3f> sample_triangles(const TriangleMesh& mesh, double spacing_m) {
  std::vector<Eigen::Vector3f> points;
  for (const auto& t : mesh.triangles) {
    sample_triangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], spacing_m,
                    points);
  }
  return points;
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
