#include "incline/core/presets.hpp"

#include <stdexcept>

namespace incline {
namespace {

Preset default_preset() {
  Preset p;
  p.name = "default";
  p.summary = "incline's measured defaults (bench/reports/parameter-defaults.md)";
  p.laser.type = SourceParams::Type::kLaser;
  p.cloud.type = SourceParams::Type::kPointCloud;
  // A cloud has ~30x a laser's readings: it may count as more. It is cast
  // to the laser's 30 m: the 20 m cut of 2026-12-14 (far ground returns at
  // grazing incidence) lost a robot along a long wall, and the incidence-
  // aware sigma now weighs those returns (bench/reports/2026-12-17-defaults,
  // "Routes away from the house").
  p.cloud.effective_readings = 300.0;
  // Half a VLP-16's scan: as accurate as the whole one on the paper world
  // and the demo, 22 % less time per correction; a denser lidar costs the same.
  p.cloud.max_readings = 15000;
  return p;
}

/// The paper's simulation settings (its summit config, the 2D + 3D lidar
/// one; ../shared/reference/mh_amcl_upstream.md section 8) in incline's
/// model, for A/B runs against MH-AMCL. What upstream does by accident
/// (the additive weights, init_error squared as a std) is not copied; where
/// a parameter means something else here, the value is converted.
Preset paper_preset() {
  Preset p = default_preset();
  p.name = "paper";
  p.summary = "the paper's settings (summit simulation config) in incline's model, for A/B";
  LocalizerParams& lp = p.params;
  lp.backend = "embree";  // the exact voxels, castRay's answers
  // None of incline's additions to the beam model and the terrain.
  lp.terrain.interpolate = false;
  lp.tilt_search_step_rad = 0.0;
  lp.beam_model.incidence_position_sigma_m = 0.0;
  lp.beam_model.incidence_tilt_sigma_rad = 0.0;
  lp.init_error_x = 0.1;
  lp.init_error_y = 0.1;
  lp.init_error_yaw = 0.02;
  // The configs' translation_noise and rotation_noise (0.1) under the same
  // names. Upstream applies them as a fraction of each 10 ms step (about
  // 0.01 m after 1 m), which is too little to follow the simulator's 5 %
  // odometry drift: converted so, every route ended 0.5-3.8 m off
  // (bench/reports/2026-12-17-defaults). The reseed jitter stays incline's
  // stated one (upstream's init_error^2 is its bug B4).
  lp.motion.translation_noise = 0.1;
  lp.motion.rotation_noise = 0.1;
  lp.odom_calibration.memory_m = 0.0;  // upstream uses the odometry as it reads
  lp.odom_heading_calibration.memory_m = 0.0;
  lp.reseed.ess_fraction = 0.0;  // the fixed 3 s period only
  lp.reseed.percentage_losers = 0.9;
  lp.reseed.percentage_winners = 0.03;
  lp.reseed.min_particles = 60;
  lp.reseed.max_particles = 200;
  lp.reseed.particles_step = 30;
  lp.init_particles = (lp.reseed.min_particles + lp.reseed.max_particles) / 2;  // upstream's start
  lp.reseed.low_quality_threshold = 0.25;
  lp.reseed.good_quality_threshold = 0.5;
  lp.predict_rate_hz = 100.0;
  lp.correct_rate_hz = 10.0;
  lp.reseed_rate_hz = 1.0 / 3.0;
  p.laser.effective_readings = 60.0;  // Nav2 AMCL's max_beams; upstream sums the scores
  p.cloud.effective_readings = 60.0;
  p.laser.distance_perception_error = 0.15;
  p.laser.max_perception_distance = 1000.0;  // upstream casts to the scan's range_max
  p.cloud.distance_perception_error = 0.15;
  p.cloud.max_perception_distance = 10.0;
  p.cloud.point_step = 50;
  p.cloud.max_readings = 0;  // upstream has no cap
  return p;
}

/// Large, open outdoor worlds with a long-range lidar: the default, with
/// the cloud cast to 100 m and counted as 600 effective readings. Far from
/// buildings a short cut leaves only smooth ground, which holds no heading:
/// on a 250 m generated world's open 400 m route (2D + helios-32, seed 4)
/// 20 m (the default then) lost the robot (44 m mean), 50 m too (19 m), 100 m read
/// 0.108 / 0.540 m and 100 m with 600 readings 0.078 / 0.292 m. On the
/// small worlds, where 20 m reaches the walls, 100 m costs 16 % more time
/// and raised the demo's max from 0.088 to 0.111 m. The cloud keeps one
/// reading per 2 m cube (about 500 of a helios-32's 57,600): on two 200 m
/// routes (helios-32 alone) 0.050 m mean against 0.085 and 0.066 with the
/// 15,000 cap, at 2-2.6x the speed; the same 500 thinned evenly lost the
/// robot on one (bench/reports/2026-12-18-outdoor-scale/, section 9).
Preset outdoor_preset() {
  Preset p = default_preset();
  p.name = "outdoor";
  p.summary =
      "the defaults with the cloud cast to 100 m (600 effective readings, one per 2 m cube), for "
      "large open worlds";
  p.cloud.max_perception_distance = 100.0;
  p.cloud.effective_readings = 600.0;
  p.cloud.voxel_size_m = 2.0;
  return p;
}

}  // namespace

SourceParams Preset::source(std::string source_name, SourceParams::Type type) const {
  SourceParams s = type == SourceParams::Type::kLaser ? laser : cloud;
  s.name = std::move(source_name);
  s.type = type;
  return s;
}

const std::vector<Preset>& presets() {
  static const std::vector<Preset> all{default_preset(), paper_preset(), outdoor_preset()};
  return all;
}

const Preset& preset(std::string_view name) {
  std::string known;
  for (const Preset& p : presets()) {
    if (p.name == name) return p;
    known += (known.empty() ? "" : ", ") + p.name;
  }
  throw std::invalid_argument("unknown preset '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace incline
