#pragma once
/// \file
/// Procedural outdoor worlds of any size for the simulator (issue 19): rolling
/// hills and valleys, paved roads, buildings of one or two levels with doors
/// and an indoor ramp, trees, poles, fences, parked vehicles, low walls, and
/// open stretches with nothing in them. Deterministic by seed.

#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "incline/core/mesh.hpp"

namespace incline::eval {

/// What the generator makes.
struct OutdoorWorldParams {
  double size_m{250.0};        ///< side of the square world, centred on (0, 0); [20, 2000]
  std::uint64_t seed{1};       ///< every placement and every hill
  double ground_step_m{1.0};   ///< terrain triangle size, m; (0, 10]
  double max_slope_deg{20.0};  ///< the steepest open ground (pads and roads are flatter)
};

/// The ground and its objects, and the height of the ground alone (terrain,
/// building pads and roads; not the objects), for placing routes.
class OutdoorWorld {
 public:
  explicit OutdoorWorld(const OutdoorWorldParams& params);
  ~OutdoorWorld();
  OutdoorWorld(OutdoorWorld&&) noexcept;
  OutdoorWorld& operator=(OutdoorWorld&&) noexcept;

  [[nodiscard]] const TriangleMesh& mesh() const { return mesh_; }
  [[nodiscard]] const OutdoorWorldParams& params() const { return params_; }
  /// Height of the bare ground at (x, y) (outside the world: its edge's).
  [[nodiscard]] double ground_z(double x, double y) const;
  /// The number of buildings, trees, poles, fences, vehicles and walls placed.
  struct Counts {
    int buildings{0}, two_level_buildings{0}, trees{0}, poles{0}, fences{0}, vehicles{0}, walls{0},
        roads{0};
  };
  [[nodiscard]] const Counts& counts() const { return counts_; }
  /// A road's centre line: along x at y = `at`, or along y at x = `at`;
  /// 6 m wide, level across, curbs at its edges.
  struct RoadLine {
    bool along_x;
    double at;
  };
  [[nodiscard]] std::vector<RoadLine> roads() const;

 private:
  struct Terrain;
  OutdoorWorldParams params_;
  TriangleMesh mesh_;
  Counts counts_;
  std::unique_ptr<Terrain> terrain_;
};

/// "outdoor:SIZE_M:SEED" (e.g. "outdoor:1000:3") as parameters; nullopt if
/// `spec` does not start with "outdoor:". Throws std::invalid_argument naming
/// the spec when the rest is malformed or out of range.
std::optional<OutdoorWorldParams> parse_outdoor_spec(std::string_view spec);

}  // namespace incline::eval
