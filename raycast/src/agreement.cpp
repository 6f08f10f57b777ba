#include "incline/raycast/agreement.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace incline::raycast {
namespace {

bool has_voxel(RayStatus s) { return s == RayStatus::kHit || s == RayStatus::kOriginOccupied; }

/// Distance from `x` to the nearest voxel boundary plane on one axis.
double boundary_distance(double x, double res) {
  const double f = x / res - std::floor(x / res);
  return std::min(f, 1.0 - f) * res;
}

/// Whether the point at `range` along the ray lies on a voxel edge: at least
/// two of its coordinates on voxel boundaries (one is the face it enters).
bool on_edge(const Ray& ray, double range, double res) {
  const Eigen::Vector3d d = ray.direction.cast<double>().normalized();
  const Eigen::Vector3d p = ray.origin.cast<double>() + range * d;
  // Float rays are good to about 1e-6 relative; allow generous slack.
  const double eps = std::max(1e-4, 1e-5 * range) + 1e-3 * res;
  int on = 0;
  for (int a = 0; a < 3; ++a) on += boundary_distance(p[a], res) < eps ? 1 : 0;
  return on >= 2;
}

DisagreementCategory categorise(const Ray& ray, const RayResult& ref, const RayResult& cand,
                                double res) {
  if (ref.status == RayStatus::kOriginOccupied || cand.status == RayStatus::kOriginOccupied) {
    return DisagreementCategory::kOriginOccupied;
  }
  const bool ref_hit = ref.status == RayStatus::kHit;
  const bool cand_hit = cand.status == RayStatus::kHit;
  if (ref_hit != cand_hit) {
    const RayResult& h = ref_hit ? ref : cand;
    const double centre_dist = (h.voxel_centre - ray.origin).cast<double>().norm();
    if (std::abs(centre_dist - static_cast<double>(ray.max_range_m)) <= res * std::sqrt(3.0)) {
      return DisagreementCategory::kMaxRange;
    }
    if (on_edge(ray, h.range_m, res)) return DisagreementCategory::kGrazing;
    return DisagreementCategory::kOther;
  }
  if (ref_hit && cand_hit) {
    const double nearer = std::min(ref.range_m, cand.range_m);
    if (on_edge(ray, nearer, res)) return DisagreementCategory::kGrazing;
    // Two different voxels entered at the same point: a tie on an edge.
    if (std::abs(static_cast<double>(ref.range_m) - cand.range_m) < 1e-3 * res &&
        (on_edge(ray, ref.range_m, res) || on_edge(ray, cand.range_m, res))) {
      return DisagreementCategory::kGrazing;
    }
  }
  return DisagreementCategory::kOther;
}

}  // namespace

std::string to_string(DisagreementCategory c) {
  switch (c) {
    case DisagreementCategory::kGrazing:
      return "grazing_edge_or_corner";
    case DisagreementCategory::kOriginOccupied:
      return "origin_in_occupied_voxel";
    case DisagreementCategory::kMaxRange:
      return "max_range_boundary";
    case DisagreementCategory::kOther:
      return "other";
  }
  return "other";
}

AgreementReport compare_results(std::span<const Ray> rays, std::span<const RayResult> reference,
                                std::span<const RayResult> candidate, double resolution_m,
                                std::size_t max_examples) {
  if (rays.size() != reference.size() || rays.size() != candidate.size()) {
    throw std::invalid_argument("compare_results: rays and results differ in length");
  }
  AgreementReport report;
  report.rays = rays.size();
  std::size_t same_status = 0;
  std::size_t same_voxel = 0;
  std::vector<double> diffs;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const RayResult& a = reference[i];
    const RayResult& b = candidate[i];
    bool agree = a.status == b.status;
    same_status += agree ? 1 : 0;
    if (agree && has_voxel(a.status)) agree = a.voxel_centre == b.voxel_centre;
    if (agree) {
      ++same_voxel;
      if (a.status == RayStatus::kHit) {
        diffs.push_back(std::abs(static_cast<double>(a.range_m) - b.range_m));
      }
      continue;
    }
    ++report.disagreements;
    const DisagreementCategory c = categorise(rays[i], a, b, resolution_m);
    ++report.categories[to_string(c)];
    if (report.examples.size() < max_examples) {
      report.examples.push_back(Disagreement{i, rays[i], a, b, c});
    }
  }
  if (!rays.empty()) {
    report.same_hit_miss = static_cast<double>(same_status) / static_cast<double>(rays.size());
    report.same_voxel = static_cast<double>(same_voxel) / static_cast<double>(rays.size());
  }
  report.both_hit = diffs.size();
  if (!diffs.empty()) {
    std::sort(diffs.begin(), diffs.end());
    auto quantile = [&](double q) {
      return diffs[std::min(diffs.size() - 1,
                            static_cast<std::size_t>(q * static_cast<double>(diffs.size())))];
    };
    report.range_diff_max_m = diffs.back();
    report.range_diff_p999_m = quantile(0.999);
    report.range_diff_median_m = quantile(0.5);
  }
  return report;
}

}  // namespace incline::raycast
