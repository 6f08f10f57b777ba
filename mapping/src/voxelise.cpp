#include "incline/mapping/voxelise.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <octomap/OcTree.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <Eigen/Geometry>

#include "occupied_leaves.hpp"

namespace incline::mapping {
namespace {

constexpr double kHalfRange = 32768.0;  // OctoMap's tree_max_val at depth 16
constexpr int kBandRows = 32;           // voxel rows per parallel work item

/// One voxel and the highest point seen in it, before duplicates are merged.
struct Entry {
  std::uint64_t key;
  float top_z;
};

/// Sorts `entries` by key and merges duplicates, keeping the highest top.
void sort_and_merge(std::vector<Entry>& entries) {
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.key < b.key; });
  std::size_t out = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (out > 0 && entries[out - 1].key == entries[i].key) {
      entries[out - 1].top_z = std::max(entries[out - 1].top_z, entries[i].top_z);
    } else {
      entries[out++] = entries[i];
    }
  }
  entries.resize(out);
}

/// A convex polygon in voxel units (x, y, z divided by the resolution, not
/// offset): a triangle clipped by at most four planes has at most 7 vertices.
struct Polygon {
  std::array<Eigen::Vector3d, 8> v;
  int n{0};
};

/// Sutherland-Hodgman against the half-space coordinate `axis` >= `bound`
/// (`keep_above`) or <= `bound`. A vertex made by the cut gets exactly
/// `bound`, so that "on the boundary" tests below are exact. Works for
/// degenerate polygons (a segment given as a, b, b) too.
void clip(const Polygon& in, int axis, double bound, bool keep_above, Polygon& out) {
  out.n = 0;
  auto inside = [&](const Eigen::Vector3d& p) {
    return keep_above ? p[axis] >= bound : p[axis] <= bound;
  };
  for (int i = 0; i < in.n; ++i) {
    const Eigen::Vector3d& a = in.v[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& b = in.v[static_cast<std::size_t>((i + 1) % in.n)];
    const bool ia = inside(a);
    const bool ib = inside(b);
    if (ia) out.v[static_cast<std::size_t>(out.n++)] = a;
    if (ia != ib) {
      const double t = (bound - a[axis]) / (b[axis] - a[axis]);
      Eigen::Vector3d p = a + t * (b - a);
      p[axis] = bound;
      out.v[static_cast<std::size_t>(out.n++)] = p;
    }
  }
}

/// Whether every vertex of `p` lies on the plane `axis` = `bound`.
bool all_on(const Polygon& p, int axis, double bound) {
  for (int i = 0; i < p.n; ++i) {
    if (p.v[static_cast<std::size_t>(i)][axis] != bound) return false;
  }
  return true;
}

std::pair<double, double> range_of(const Polygon& p, int axis) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (int i = 0; i < p.n; ++i) {
    lo = std::min(lo, p.v[static_cast<std::size_t>(i)][axis]);
    hi = std::max(hi, p.v[static_cast<std::size_t>(i)][axis]);
  }
  return {lo, hi};
}

/// Floor of a coordinate in voxel units as an OctoMap key.
unsigned key_of(double units) {
  return static_cast<unsigned>(static_cast<int>(std::floor(units)) + static_cast<int>(kHalfRange));
}

/// Appends the voxels of `tri` (voxel units) in rows [row_lo, row_hi] (keys).
void rasterise(const Polygon& tri, unsigned row_lo, unsigned row_hi, double resolution,
               std::vector<Entry>& out) {
  const auto [v_lo, v_hi] = range_of(tri, 1);
  const unsigned r0 = std::max(row_lo, key_of(v_lo));
  const unsigned r1 = std::min(row_hi, key_of(v_hi));
  Polygon a;
  Polygon row;
  Polygon b;
  Polygon cell;
  for (unsigned ky = r0; ky <= r1; ++ky) {
    const double y0 = static_cast<double>(ky) - kHalfRange;
    clip(tri, 1, y0, true, a);
    clip(a, 1, y0 + 1.0, false, row);
    // A point on the row's upper boundary belongs to the next row.
    if (row.n == 0 || all_on(row, 1, y0 + 1.0)) continue;
    const auto [u_lo, u_hi] = range_of(row, 0);
    for (unsigned kx = key_of(u_lo), kx1 = key_of(u_hi); kx <= kx1; ++kx) {
      const double x0 = static_cast<double>(kx) - kHalfRange;
      clip(row, 0, x0, true, b);
      clip(b, 0, x0 + 1.0, false, cell);
      if (cell.n == 0 || all_on(cell, 0, x0 + 1.0) || all_on(cell, 1, y0 + 1.0)) continue;
      const auto [w_lo, w_hi] = range_of(cell, 2);
      const unsigned kz1 = key_of(w_hi);
      for (unsigned kz = key_of(w_lo); kz <= kz1; ++kz) {
        // The highest point of the piece inside this voxel: its top face,
        // or the piece's own top in the highest voxel.
        const double top = kz == kz1 ? w_hi : static_cast<double>(kz) + 1.0 - kHalfRange;
        out.push_back({OccupiedVoxels::pack(kx, ky, kz), static_cast<float>(top * resolution)});
      }
    }
  }
}

void check_resolution(double resolution_m, const char* what) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument(std::string(what) + ": resolution must be > 0");
  }
}

OccupiedVoxels from_entries(std::vector<Entry>&& entries, double resolution_m) {
  OccupiedVoxels voxels;
  voxels.resolution_m = resolution_m;
  voxels.keys.reserve(entries.size());
  voxels.surface_z_m.reserve(entries.size());
  for (const Entry& e : entries) {
    voxels.keys.push_back(e.key);
    voxels.surface_z_m.push_back(e.top_z);
  }
  std::vector<Entry>().swap(entries);
  return voxels;
}

}  // namespace

OccupiedVoxels voxelise_triangles(const TriangleMesh& mesh, double resolution_m,
                                  std::size_t max_voxels) {
  check_resolution(resolution_m, "voxelise_triangles");
  const double inv = 1.0 / resolution_m;
  // The usable triangles in voxel units, and the rows each spans.
  const std::size_t nv = mesh.vertices.size();
  std::vector<std::uint32_t> usable;
  std::vector<std::pair<unsigned, unsigned>> rows;
  unsigned row_min = 0xFFFFU;
  unsigned row_max = 0;
  auto units = [&](std::uint32_t i) {
    return Eigen::Vector3d(inv * static_cast<double>(mesh.vertices[i].x()),
                           inv * static_cast<double>(mesh.vertices[i].y()),
                           inv * static_cast<double>(mesh.vertices[i].z()));
  };
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    if (tri[0] >= nv || tri[1] >= nv || tri[2] >= nv) {
      throw std::invalid_argument("voxelise_triangles: triangle " + std::to_string(t) +
                                  " indexes past the " + std::to_string(nv) + " vertices");
    }
    bool ok = true;
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (int k = 0; k < 3 && ok; ++k) {
      const Eigen::Vector3d p = units(tri[k]);
      ok = p.allFinite() && (p.array() >= -kHalfRange).all() && (p.array() < kHalfRange).all();
      lo = std::min(lo, p.y());
      hi = std::max(hi, p.y());
    }
    if (!ok) continue;
    usable.push_back(static_cast<std::uint32_t>(t));
    rows.emplace_back(key_of(lo), key_of(hi));
    row_min = std::min(row_min, rows.back().first);
    row_max = std::max(row_max, rows.back().second);
  }
  if (usable.empty()) {
    throw std::invalid_argument("voxelise_triangles: no triangle with finite vertices in range");
  }
  // What the triangles will cover, before any of it is allocated: a
  // triangle touches about its area plus its perimeter plus one voxel (in
  // voxel units). One huge triangle in a small file would otherwise ask
  // for gigabytes.
  double expected = 0.0;
  for (const std::uint32_t t : usable) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d a = units(tri[0]), b = units(tri[1]), c = units(tri[2]);
    expected +=
        0.5 * (b - a).cross(c - a).norm() + (b - a).norm() + (c - b).norm() + (a - c).norm() + 1.0;
  }
  if (expected > static_cast<double>(max_voxels)) {
    throw std::invalid_argument(
        "voxelise_triangles: the triangles cover about " + std::to_string(std::llround(expected)) +
        " voxels at " + std::to_string(resolution_m) + " m, more than the limit of " +
        std::to_string(max_voxels) + " (about " +
        std::to_string(max_voxels * sizeof(Entry) >> 20U) +
        " MB; a coarser resolution, or a mesh in other units than metres?)");
  }
  // Triangles by band of rows (counted, then filled: one array).
  const std::size_t bands = (row_max - row_min) / kBandRows + 1;
  std::vector<std::size_t> start(bands + 1, 0);
  for (const auto& [r0, r1] : rows) {
    for (unsigned b = (r0 - row_min) / kBandRows; b <= (r1 - row_min) / kBandRows; ++b)
      ++start[b + 1];
  }
  for (std::size_t b = 0; b < bands; ++b) start[b + 1] += start[b];
  std::vector<std::uint32_t> members(start[bands]);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < usable.size(); ++i) {
      const auto [r0, r1] = rows[i];
      for (unsigned b = (r0 - row_min) / kBandRows; b <= (r1 - row_min) / kBandRows; ++b)
        members[fill[b]++] = static_cast<std::uint32_t>(i);
    }
  }
  std::vector<std::vector<Entry>> per_band(bands);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, bands, 1), [&](const auto& range) {
    for (std::size_t b = range.begin(); b != range.end(); ++b) {
      const auto lo = static_cast<unsigned>(row_min + b * kBandRows);
      const unsigned hi = lo + kBandRows - 1;
      std::vector<Entry>& out = per_band[b];
      Polygon tri;
      tri.n = 3;
      for (std::size_t m = start[b]; m < start[b + 1]; ++m) {
        const auto& t = mesh.triangles[usable[members[m]]];
        for (int k = 0; k < 3; ++k) tri.v[static_cast<std::size_t>(k)] = units(t[k]);
        rasterise(tri, lo, hi, resolution_m, out);
      }
      sort_and_merge(out);
    }
  });
  // Bands hold disjoint, ascending rows: concatenated, they are sorted.
  std::size_t total = 0;
  for (const auto& band : per_band) total += band.size();
  OccupiedVoxels voxels;
  voxels.resolution_m = resolution_m;
  voxels.keys.reserve(total);
  voxels.surface_z_m.reserve(total);
  for (auto& band : per_band) {
    for (const Entry& e : band) {
      voxels.keys.push_back(e.key);
      voxels.surface_z_m.push_back(e.top_z);
    }
    std::vector<Entry>().swap(band);
  }
  return voxels;
}

/// One voxel of a point cloud before duplicates are merged: how many points
/// fell in it and the sum of their positions inside it (in voxels, from its
/// lower corner), whose mean is where the points lie in it.
struct PointEntry {
  std::uint64_t key;
  std::uint32_t count;
  std::array<float, 3> sum;
};

/// The order of point entries: by key, then by everything else, so that
/// the duplicates of a key are summed in one order however the sort ran.
bool point_before(const PointEntry& a, const PointEntry& b) {
  if (a.key != b.key) return a.key < b.key;
  if (a.count != b.count) return a.count < b.count;
  return a.sum < b.sum;
}

struct PointVoxeliser::State {
  double resolution;
  double inv;
  std::vector<PointEntry> merged;
  std::vector<PointEntry> chunk;
  std::vector<PointEntry> next;

  /// Sorts the pending chunk and merges it into what came before.
  void flush() {
    if (chunk.empty()) return;
    tbb::parallel_sort(chunk.begin(), chunk.end(), point_before);
    next.clear();
    next.reserve(merged.size() + chunk.size());
    std::merge(merged.begin(), merged.end(), chunk.begin(), chunk.end(), std::back_inserter(next),
               [](const PointEntry& a, const PointEntry& b) { return a.key < b.key; });
    // Sorted by key: each run of one key becomes one entry.
    std::size_t out = 0;
    for (std::size_t i = 0; i < next.size(); ++i) {
      PointEntry& last = next[out == 0 ? 0 : out - 1];
      if (out > 0 && last.key == next[i].key) {
        // Past 2^32 points in one voxel its mean is known well enough.
        if (next[i].count <= std::numeric_limits<std::uint32_t>::max() - last.count) {
          last.count += next[i].count;
          for (std::size_t a = 0; a < 3; ++a) last.sum[a] += next[i].sum[a];
        }
      } else {
        next[out++] = next[i];
      }
    }
    next.resize(out);
    merged.swap(next);
    chunk.clear();
  }
};

PointVoxeliser::PointVoxeliser(double resolution_m) {
  check_resolution(resolution_m, "voxelise_points");
  state_ = std::make_unique<State>();
  state_->resolution = resolution_m;
  state_->inv = 1.0 / resolution_m;
}

PointVoxeliser::~PointVoxeliser() = default;

void PointVoxeliser::add(std::span<const Eigen::Vector3f> points) {
  // In chunks, each merged into what came before: memory follows the
  // voxels, not the points.
  constexpr std::size_t kChunk = std::size_t{1} << 21U;
  State& s = *state_;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d u = s.inv * p.cast<double>();
    if (!u.allFinite() || !(u.array() >= -kHalfRange).all() || !(u.array() < kHalfRange).all())
      continue;
    const Eigen::Vector3d lower = u.array().floor();
    const Eigen::Vector3f inside = (u - lower).cast<float>();
    s.chunk.push_back({OccupiedVoxels::pack(key_of(u.x()), key_of(u.y()), key_of(u.z())),
                       1U,
                       {inside.x(), inside.y(), inside.z()}});
    if (s.chunk.size() == kChunk) s.flush();
  }
}

OccupiedVoxels PointVoxeliser::finish() {
  State& s = *state_;
  s.flush();
  if (s.merged.empty()) {
    throw std::invalid_argument("voxelise_points: the point cloud has no finite points");
  }
  std::vector<raycast::VoxelCentroids::Entry> centroids;
  centroids.reserve(s.merged.size());
  std::vector<Entry> entries;
  entries.reserve(s.merged.size());
  for (const PointEntry& e : s.merged) {
    const double mean_z = static_cast<double>(e.sum[2]) / e.count;
    const double lower_z = static_cast<double>(OccupiedVoxels::kz(e.key)) - kHalfRange;
    entries.push_back({e.key, static_cast<float>((lower_z + mean_z) * s.resolution)});
    raycast::VoxelCentroids::Entry c{
        raycast::VoxelCentroids::pack({static_cast<int>(OccupiedVoxels::kx(e.key)),
                                       static_cast<int>(OccupiedVoxels::ky(e.key)),
                                       static_cast<int>(OccupiedVoxels::kz(e.key))}),
        {}};
    for (std::size_t a = 0; a < 3; ++a) {
      c.fraction[a] = raycast::VoxelCentroids::quantise(static_cast<double>(e.sum[a]) / e.count);
    }
    centroids.push_back(c);
  }
  std::vector<PointEntry>().swap(s.merged);
  OccupiedVoxels voxels = from_entries(std::move(entries), s.resolution);
  voxels.centroids = std::make_shared<const raycast::VoxelCentroids>(std::move(centroids));
  voxels.heights_are_means = true;
  return voxels;
}

OccupiedVoxels voxelise_points(std::span<const Eigen::Vector3f> points, double resolution_m) {
  PointVoxeliser v(resolution_m);
  v.add(points);
  return v.finish();
}

OccupiedVoxels voxels_of(const octomap::OcTree& tree) {
  std::vector<Entry> entries;
  const float unknown = std::numeric_limits<float>::quiet_NaN();
  detail::for_each_occupied_leaf(tree, [&](const octomap::OcTreeKey& lo, int size, float) {
    for (int dy = 0; dy < size; ++dy) {
      for (int dx = 0; dx < size; ++dx) {
        for (int dz = 0; dz < size; ++dz) {
          entries.push_back({OccupiedVoxels::pack(lo[0] + dx, lo[1] + dy, lo[2] + dz), unknown});
        }
      }
    }
  });
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.key < b.key; });
  return from_entries(std::move(entries), tree.getResolution());
}

std::unique_ptr<octomap::OcTree> octree_from_voxels(const OccupiedVoxels& voxels) {
  check_resolution(voxels.resolution_m, "octree_from_voxels");
  if (voxels.empty()) throw std::invalid_argument("octree_from_voxels: no occupied voxel");
  auto tree = std::make_unique<octomap::OcTree>(voxels.resolution_m);
  for (const std::uint64_t k : voxels.keys) {
    const octomap::OcTreeKey key(static_cast<octomap::key_type>(OccupiedVoxels::kx(k)),
                                 static_cast<octomap::key_type>(OccupiedVoxels::ky(k)),
                                 static_cast<octomap::key_type>(OccupiedVoxels::kz(k)));
    tree->updateNode(key, true, /*lazy_eval=*/true);
  }
  tree->updateInnerOccupancy();
  tree->toMaxLikelihood();
  tree->prune();
  return tree;
}

raycast::VoxelCentroids surface_centroids(const TriangleMesh& mesh, double resolution_m,
                                          std::size_t max_samples) {
  check_resolution(resolution_m, "surface_centroids");
  const raycast::KeySpace keys{resolution_m};
  const double step = 0.25 * resolution_m;
  // Each usable triangle in its own plane: A, B its longest edge, e1 along
  // it, e2 across towards C; sampled on a grid of `step` over the c x h
  // rectangle, so that a sliver costs what its area does.
  struct Frame {
    Eigen::Vector3d a, e1, e2;
    double c, h, cx;  // |AB|, C's height over AB, C's coordinate along e1
    std::uint32_t nu, nv;
  };
  std::vector<Frame> frames;
  double samples = 0.0;
  for (const auto& tri : mesh.triangles) {
    if (tri[0] >= mesh.vertices.size() || tri[1] >= mesh.vertices.size() ||
        tri[2] >= mesh.vertices.size()) {
      continue;
    }
    std::array<Eigen::Vector3d, 3> v{mesh.vertices[tri[0]].cast<double>(),
                                     mesh.vertices[tri[1]].cast<double>(),
                                     mesh.vertices[tri[2]].cast<double>()};
    if (!v[0].allFinite() || !v[1].allFinite() || !v[2].allFinite()) continue;
    // Rotate the corners so that v[0] -> v[1] is the longest edge.
    int longest = 0;
    for (int e = 1; e < 3; ++e) {
      if ((v[(e + 1) % 3] - v[e]).squaredNorm() >
          (v[(longest + 1) % 3] - v[longest]).squaredNorm()) {
        longest = e;
      }
    }
    std::rotate(v.begin(), v.begin() + longest, v.end());
    Frame f;
    f.a = v[0];
    f.c = (v[1] - v[0]).norm();
    if (!(f.c > 0.0)) continue;
    f.e1 = (v[1] - v[0]) / f.c;
    const Eigen::Vector3d ac = v[2] - v[0];
    f.cx = ac.dot(f.e1);
    const Eigen::Vector3d across = ac - f.cx * f.e1;
    f.h = across.norm();
    if (!(f.h > 0.0)) continue;  // no area
    f.e2 = across / f.h;
    // Counted in doubles first: a sliver 10^9 m long (the mesh fuzz target)
    // needs more samples than a 32-bit count holds.
    const double nu = std::max(1.0, std::ceil(f.c / step));
    const double nv = std::max(1.0, std::ceil(f.h / step));
    samples += nu * nv;
    if (samples > static_cast<double>(max_samples)) return {};
    f.nu = static_cast<std::uint32_t>(nu);  // each under max_samples
    f.nv = static_cast<std::uint32_t>(nv);
    frames.push_back(f);
  }
  struct Sum {
    Eigen::Vector3d weighted{Eigen::Vector3d::Zero()};
    double weight{0.0};
  };
  std::unordered_map<std::uint64_t, Sum> sums;
  // Neighbouring samples mostly share a voxel (four to a voxel along a
  // row): the last voxel's sum is kept at hand (a node of the map: its
  // address survives rehashing).
  std::uint64_t last_key = 0;
  Sum* last = nullptr;
  const auto add = [&](const Eigen::Vector3d& p, double w) {
    raycast::VoxelKey k;
    if (!keys.key_of(p, k)) return;
    const std::uint64_t packed = raycast::VoxelCentroids::pack(k);
    if (last == nullptr || packed != last_key) {
      last = &sums[packed];
      last_key = packed;
    }
    last->weighted += w * p;
    last->weight += w;
  };
  for (const Frame& f : frames) {
    // In the plane: A = (0, 0), B = (c, 0), C = (cx, h). A point (s, t)
    // with 0 <= t <= h is inside when it is right of AC and left of BC.
    // Two passes, the first counting, so that no triangle's samples are
    // ever held (one triangle may have 2^27 of them).
    const double du = f.c / f.nu;
    const double dv = f.h / f.nv;
    const auto each_inside = [&](auto&& visit) {
      for (std::uint32_t j = 0; j < f.nv; ++j) {
        const double t = (j + 0.5) * dv;
        for (std::uint32_t i = 0; i < f.nu; ++i) {
          const double s = (i + 0.5) * du;
          if (s * f.h - t * f.cx < 0.0 || (s - f.c) * f.h - t * (f.cx - f.c) > 0.0) continue;
          visit(s, t);
        }
      }
    };
    std::size_t count = 0;
    each_inside([&](double, double) { ++count; });
    const double area = 0.5 * f.c * f.h;
    if (count == 0) {  // smaller than a sample's cell: its centroid
      add(f.a + (f.c + f.cx) / 3.0 * f.e1 + f.h / 3.0 * f.e2, area);
      continue;
    }
    const double w = area / static_cast<double>(count);
    each_inside([&](double s, double t) { add(f.a + s * f.e1 + t * f.e2, w); });
  }
  std::vector<raycast::VoxelCentroids::Entry> entries;
  entries.reserve(sums.size());
  for (const auto& [packed, s] : sums) {
    if (!(s.weight > 0.0)) continue;
    const Eigen::Vector3d centroid = s.weighted / s.weight;
    raycast::VoxelCentroids::Entry e{packed, {}};
    const raycast::VoxelKey key = raycast::VoxelCentroids::unpack(packed);
    for (int axis = 0; axis < 3; ++axis) {
      const auto a = static_cast<std::size_t>(axis);
      e.fraction[a] =
          raycast::VoxelCentroids::quantise((centroid[axis] - keys.lower(key[a])) / resolution_m);
    }
    entries.push_back(e);
  }
  return raycast::VoxelCentroids(std::move(entries));
}

OccupiedVoxels voxelise_mesh(const TriangleMesh& mesh, double resolution_m) {
  OccupiedVoxels voxels = voxelise_triangles(mesh, resolution_m);
  if (raycast::VoxelCentroids c = surface_centroids(mesh, resolution_m); !c.empty()) {
    voxels.centroids = std::make_shared<const raycast::VoxelCentroids>(std::move(c));
  }
  return voxels;
}

}  // namespace incline::mapping
