#pragma once
/// \file
/// Ray-for-ray comparison of two backends' answers on the same rays: the
/// measure behind `incline raycast verify` and the agreement tests.

#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "incline/core/ray_caster.hpp"

namespace incline::raycast {

/// Why two backends disagreed on a ray.
enum class DisagreementCategory {
  kGrazing,         ///< the ray passes through a voxel edge or corner at the hit
  kOriginOccupied,  ///< one backend found the origin inside an occupied voxel
  kMaxRange,        ///< the hit voxel's centre is within a voxel of max range
  kOther,           ///< none of the above: a real bug
};

/// "grazing_edge_or_corner", "origin_in_occupied_voxel", "max_range_boundary", "other".
std::string to_string(DisagreementCategory c);

/// One ray the backends answered differently.
struct Disagreement {
  std::size_t index{0};
  Ray ray;
  RayResult reference;
  RayResult candidate;
  DisagreementCategory category{DisagreementCategory::kOther};
};

/// Summary of a comparison.
struct AgreementReport {
  std::size_t rays{0};
  double same_hit_miss{1.0};     ///< fraction with the same status
  double same_voxel{1.0};        ///< fraction with the same status and, if hit, the same voxel
  std::size_t both_hit{0};       ///< rays where both hit the same voxel
  double range_diff_max_m{0.0};  ///< over `both_hit` rays, |range_ref - range_cand|
  double range_diff_p999_m{0.0};
  double range_diff_median_m{0.0};
  std::size_t disagreements{0};
  std::map<std::string, std::size_t> categories;  ///< count per category name
  std::vector<Disagreement> examples;             ///< the first `max_examples`
};

/// Compares `candidate` with `reference`, both answers to `rays` from maps of
/// voxel size `resolution_m`.
AgreementReport compare_results(std::span<const Ray> rays, std::span<const RayResult> reference,
                                std::span<const RayResult> candidate, double resolution_m,
                                std::size_t max_examples = 20);

}  // namespace incline::raycast
