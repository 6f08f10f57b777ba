#include "incline/core/beam_pattern.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace incline {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

BeamPattern make_spinning_lidar(std::string name, int rings, double min_elevation_rad,
                                double max_elevation_rad, int azimuth_steps, float max_range_m) {
  if (rings < 1 || azimuth_steps < 1) {
    throw std::invalid_argument("beam pattern '" + name +
                                "': rings and azimuth steps must be >= 1");
  }
  BeamPattern pattern{std::move(name), {}, max_range_m, rings};
  pattern.directions.reserve(static_cast<std::size_t>(rings) *
                             static_cast<std::size_t>(azimuth_steps));
  // Ring-major: consecutive beams sweep one ring, so a packet of 16 of them
  // spans 16 azimuth steps of one elevation, the most coherent grouping
  // (2.4x faster than azimuth-major on house_uneven, `incline raycast bench`).
  for (int r = 0; r < rings; ++r) {
    for (int a = 0; a < azimuth_steps; ++a) {
      const double azimuth = -std::numbers::pi + 2.0 * std::numbers::pi * a / azimuth_steps;
      const double elevation =
          rings == 1
              ? min_elevation_rad
              : min_elevation_rad + (max_elevation_rad - min_elevation_rad) * r / (rings - 1);
      pattern.directions.emplace_back(static_cast<float>(std::cos(elevation) * std::cos(azimuth)),
                                      static_cast<float>(std::cos(elevation) * std::sin(azimuth)),
                                      static_cast<float>(std::sin(elevation)));
    }
  }
  return pattern;
}

BeamPattern make_planar_scanner(std::string name, int beams, double min_angle_rad,
                                double max_angle_rad, float max_range_m) {
  if (beams < 2) {
    throw std::invalid_argument("beam pattern '" + name + "': a planar scanner needs >= 2 beams");
  }
  BeamPattern pattern{std::move(name), {}, max_range_m, 1};
  pattern.directions.reserve(static_cast<std::size_t>(beams));
  for (int b = 0; b < beams; ++b) {
    const double angle = min_angle_rad + (max_angle_rad - min_angle_rad) * b / (beams - 1);
    pattern.directions.emplace_back(static_cast<float>(std::cos(angle)),
                                    static_cast<float>(std::sin(angle)), 0.0F);
  }
  return pattern;
}

BeamPattern beam_pattern(std::string_view name) {
  // Velodyne VLP-16 data sheet: 16 channels, +-15 deg, 0.1-0.4 deg azimuth
  // resolution (0.2 deg at 10 Hz), 100 m range.
  if (name == "vlp16") return make_spinning_lidar("vlp16", 16, -15 * kDeg, 15 * kDeg, 1800, 100.0F);
  // Ouster OS1-64: 64 channels over 33.2 deg vertical field, 1024 columns.
  if (name == "os1-64") {
    return make_spinning_lidar("os1-64", 64, -16.6 * kDeg, 16.6 * kDeg, 1024, 120.0F);
  }
  // Ouster OS1-128: 128 channels over +-22.5 deg, 1024 columns, 200 m.
  if (name == "os1-128") {
    return make_spinning_lidar("os1-128", 128, -22.5 * kDeg, 22.5 * kDeg, 1024, 200.0F);
  }
  // RoboSense RS-Helios 5515 (the paper's outdoor lidar): 32 channels from
  // -55 to +15 deg (spaced evenly here; the real ones crowd near the
  // horizon), 0.2 deg azimuth steps at 10 Hz, 150 m.
  if (name == "helios-32") {
    return make_spinning_lidar("helios-32", 32, -55.0 * kDeg, 15.0 * kDeg, 1800, 150.0F);
  }
  // Hokuyo UTM-30LX: 270 deg, 0.25 deg steps (1081 beams), 30 m.
  if (name == "hokuyo-ut")
    return make_planar_scanner("hokuyo-ut", 1081, -135 * kDeg, 135 * kDeg, 30.0F);
  std::string known;
  for (const auto& n : known_beam_patterns()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown sensor '" + std::string(name) + "' (known: " + known + ")");
}

std::vector<std::string> known_beam_patterns() {
  return {"vlp16", "os1-64", "os1-128", "helios-32", "hokuyo-ut"};
}

}  // namespace incline
