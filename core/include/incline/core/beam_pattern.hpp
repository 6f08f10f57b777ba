#pragma once
/// \file
/// The beam directions of the range sensors incline knows by name.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace incline {

/// The unit directions of a sensor's beams in its own frame (x forward,
/// y left, z up). 3D patterns are stored ring-major: one ring's azimuths are
/// consecutive, so neighbouring beams are spatially coherent.
struct BeamPattern {
  std::string name;                         ///< e.g. "vlp16"
  std::vector<Eigen::Vector3f> directions;  ///< unit vectors, sensor frame
  float max_range_m{30.0F};                 ///< the sensor's rated range
  int rings{1};                             ///< 1 for a 2D scanner
};

/// The pattern named `name`: "vlp16" (16 rings, -15..+15 deg, 0.2 deg azimuth
/// step: 28,800 beams), "os1-64" (64 rings over +-16.6 deg, 1024 azimuth
/// steps: 65,536 beams), "os1-128" (128 rings over +-22.5 deg, 1024 azimuths,
/// 200 m: 131,072 beams), "helios-32" (32 rings, -55..+15 deg, 1800
/// azimuths, 150 m: 57,600 beams), "hokuyo-ut" (2D, 1081 beams over 270 deg,
/// i.e. the UTM-30LX). Throws std::invalid_argument naming the known sensors otherwise.
BeamPattern beam_pattern(std::string_view name);

/// The names `beam_pattern` accepts.
std::vector<std::string> known_beam_patterns();

/// A rotating lidar: `rings` elevation angles evenly spaced from
/// `min_elevation_rad` to `max_elevation_rad`, `azimuth_steps` azimuths over a
/// full turn.
BeamPattern make_spinning_lidar(std::string name, int rings, double min_elevation_rad,
                                double max_elevation_rad, int azimuth_steps, float max_range_m);

/// A planar scanner: `beams` directions evenly spaced from `min_angle_rad` to
/// `max_angle_rad` (inclusive) in the sensor's xy plane.
BeamPattern make_planar_scanner(std::string name, int beams, double min_angle_rad,
                                double max_angle_rad, float max_range_m);

}  // namespace incline
