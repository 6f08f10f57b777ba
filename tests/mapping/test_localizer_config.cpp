#include "incline/mapping/localizer_config.hpp"

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "incline/core/presets.hpp"
#include "incline/mapping/octree_io.hpp"

namespace incline::mapping {
namespace {

const std::string kSources =
    "correction_sources:\n"
    "  front_laser: {type: laser, distance_perception_error: 0.15}\n"
    "  pc_0: {type: pointcloud, max_perception_distance: 12.5, point_step: 4, max_readings: "
    "9000, voxel_size_m: 0.75}\n";

/// The message of the ConfigError that parsing `yaml` throws ("" if none).
std::string error_of(const std::string& yaml) {
  try {
    parse_localizer_params(yaml, "cfg.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(LocalizerConfig, ReadsKeysAndKeepsDefaults) {
  const LocalizerParams p = parse_localizer_params(
      "max_particles: 300\nmin_particles: 40\nseed: 42\nbackend: octomap\n"
      "init_pose: {x: 1.5, y: -2.0, yaw: 0.5}\ninit_error_x: 0.4\nreseed_method: low_variance\n"
      "correct_rate: 5\nplanar: true\ninclination_window: 0.5\ntilt_search_step: 0.004\n"
      "slope_sigma: 0.03\nodom_calibration: 12\nodom_calibration_prior: 4\nmin_scan_match: 0.4\n"
      "odom_heading_calibration: 40\nodom_heading_calibration_prior: 3\n"
      "interpolate_ground: false\nincidence_position_sigma: 0.01\nincidence_tilt_sigma: 0.002\n" +
          kSources,
      "cfg.yaml");
  EXPECT_EQ(p.reseed.max_particles, 300U);
  EXPECT_EQ(p.reseed.min_particles, 40U);
  EXPECT_EQ(p.seed, 42U);
  EXPECT_EQ(p.backend, "octomap");
  EXPECT_DOUBLE_EQ(p.init_pose.x(), 1.5);
  EXPECT_NEAR(p.init_pose.yaw(), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(p.init_error_x, 0.4);
  EXPECT_DOUBLE_EQ(p.init_error_y, LocalizerParams{}.init_error_y);
  EXPECT_EQ(p.reseed.method, ReseedParams::Method::kLowVariance);
  EXPECT_DOUBLE_EQ(p.correct_rate_hz, 5.0);
  EXPECT_DOUBLE_EQ(p.inclination_window_s, 0.5);
  EXPECT_DOUBLE_EQ(p.tilt_search_step_rad, 0.004);
  EXPECT_DOUBLE_EQ(p.slope_sigma_rad, 0.03);
  EXPECT_DOUBLE_EQ(p.odom_calibration.memory_m, 12.0);
  EXPECT_DOUBLE_EQ(p.odom_calibration.prior_m, 4.0);
  EXPECT_DOUBLE_EQ(p.odom_heading_calibration.memory_m, 40.0);
  EXPECT_DOUBLE_EQ(p.odom_heading_calibration.prior_m, 3.0);
  EXPECT_DOUBLE_EQ(p.min_scan_match, 0.4);
  EXPECT_EQ(LocalizerParams{}.min_scan_match, 0.0);
  EXPECT_TRUE(p.terrain.planar);
  EXPECT_FALSE(p.terrain.interpolate);
  EXPECT_TRUE(LocalizerParams{}.terrain.interpolate);
  EXPECT_DOUBLE_EQ(p.beam_model.incidence_position_sigma_m, 0.01);
  EXPECT_DOUBLE_EQ(p.beam_model.incidence_tilt_sigma_rad, 0.002);
  ASSERT_EQ(p.sources.size(), 2U);
  EXPECT_EQ(p.sources[0].name, "front_laser");
  EXPECT_EQ(p.sources[0].type, SourceParams::Type::kLaser);
  EXPECT_DOUBLE_EQ(p.sources[0].distance_perception_error, 0.15);
  EXPECT_EQ(p.sources[1].type, SourceParams::Type::kPointCloud);
  EXPECT_DOUBLE_EQ(p.sources[1].max_perception_distance, 12.5);
  EXPECT_EQ(p.sources[1].point_step, 4);
  EXPECT_EQ(p.sources[1].max_readings, 9000);
  EXPECT_DOUBLE_EQ(p.sources[1].voxel_size_m, 0.75);
}

TEST(LocalizerConfig, WrittenYamlReadsBackTheSame) {
  LocalizerParams p = parse_localizer_params(kSources, "cfg.yaml");
  p.init_pose = Pose3::from_xyz_rpy(3.25, -1.0, 0.7, 0.01, -0.02, 2.5);
  p.motion.translation_noise = 0.123;
  p.reseed.ess_fraction = 0.25;
  p.seed = 7;
  LocalizerParams q = parse_localizer_params(localizer_params_yaml(p), "round.yaml");
  // The pose goes through roll/pitch/yaw: equal to rounding.
  EXPECT_TRUE(q.init_pose.matrix().isApprox(p.init_pose.matrix(), 1e-12));
  q.init_pose = p.init_pose;
  EXPECT_EQ(localizer_params_yaml(q), localizer_params_yaml(p));
  EXPECT_DOUBLE_EQ(q.motion.translation_noise, 0.123);
  EXPECT_DOUBLE_EQ(q.reseed.ess_fraction, 0.25);
}

TEST(LocalizerConfig, ErrorsNameTheFileAndTheKey) {
  const auto expect_error = [](const std::string& yaml, const std::string& needle) {
    const std::string e = error_of(yaml);
    EXPECT_NE(e.find("cfg.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find(needle), std::string::npos) << "wanted '" << needle << "' in: " << e;
  };
  expect_error(kSources + "max_particle: 100\n", "unknown key 'max_particle'");
  expect_error(kSources + "max_particles: 100\nmax_particles: 200\n",
               "key 'max_particles' is given twice");
  expect_error("correction_sources:\n  l: {type: laser, max_readings: 5, max_readings: 6}\n",
               "key 'correction_sources.l.max_readings' is given twice");
  expect_error(kSources + "max_particles: many\n", "'max_particles' must be an integer");
  expect_error(kSources + "init_error_x: [1, 2]\n", "'init_error_x' must be a number");
  expect_error(kSources + "init_error_x: .nan\n", "'init_error_x' must be finite");
  expect_error(kSources + "init_error_x: -0.1\n", "'init_error_x'");
  expect_error(kSources + "incidence_tilt_sigma: -0.01\n", "'incidence_tilt_sigma'");
  expect_error(kSources + "min_particles: 500\n", "'max_particles' must be >= min_particles");
  expect_error(kSources + "reseed_percentage_losers: 1.5\n", "reseed_percentage_losers");
  expect_error(kSources + "init_pose: {x: 1, yaww: 2}\n", "unknown key 'init_pose.yaww'");
  expect_error(kSources + "reseed_method: best\n", "'reseed_method' must be");
  expect_error(kSources + "planar: maybe\n", "'planar' must be true or false");
  expect_error(kSources + "slope_sigma: -0.01\n", "'slope_sigma' must be in [0, 1] rad");
  expect_error(kSources + "slope_sigma: .inf\n", "'slope_sigma' must be finite");
  expect_error(kSources + "odom_calibration: -1\n",
               "'odom_calibration' must be a finite number >= 0");
  expect_error(kSources + "odom_calibration_prior: 0\n", "'odom_calibration_prior' must be > 0");
  expect_error(kSources + "odom_heading_calibration: -1\n",
               "'odom_heading_calibration' must be a finite number >= 0");
  expect_error(kSources + "odom_heading_calibration_prior: .nan\n",
               "'odom_heading_calibration_prior' must be");
  expect_error(kSources + "min_scan_match: 1.5\n", "'min_scan_match' must be in [0, 1]");
  expect_error("seed: 1\n", "'correction_sources' must name at least one source");
  // A map or a list as a key (YAML's `? key`): yaml-cpp's own bad
  // conversion escaped, naming no file (the config fuzz target found it).
  expect_error("correction_sources:\n ? lidar:\n    type: pointcloud\n",
               "'correction_sources' has a source name that is not a name");
  expect_error(kSources + "? [a, b]\n: 1\n", "has a key that is not a name");
  expect_error("correction_sources:\n  l: {type: sonar}\n", "'correction_sources.l.type'");
  expect_error("correction_sources:\n  l: {distance_perception_error: 0.1}\n",
               "'correction_sources.l.type' is missing");
  expect_error("correction_sources:\n  l: {type: laser, sigma: 0.1}\n",
               "unknown key 'correction_sources.l.sigma'");
  expect_error("correction_sources:\n  l: {type: laser, point_step: 0}\n",
               "'correction_sources.l.point_step'");
  expect_error("correction_sources:\n  l: {type: laser, max_readings: -1}\n",
               "'correction_sources.l.max_readings'");
  expect_error("correction_sources:\n  c: {type: pointcloud, voxel_size_m: -0.5}\n",
               "'correction_sources.c.voxel_size_m' must be in [0, 100] m");
  expect_error("correction_sources:\n  c: {type: pointcloud, voxel_size_m: .nan}\n",
               "'correction_sources.c.voxel_size_m'");
  expect_error("correction_sources:\n  l: {type: laser, distance_perception_error: 0}\n",
               "correction_sources.l.distance_perception_error");
  expect_error("correction_sources: [a, b]\n", "'correction_sources' must map");
  expect_error("[1, 2, 3]\n", "must be a map");
  expect_error("a: [1, 2\n", "invalid YAML");
}

// The defaults the README lists are the defaults the code has.
TEST(LocalizerConfig, ReadmeDefaultsAreTheCodesDefaults) {
  std::ifstream in(std::string(INCLINE_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(in) << "README.md not found";
  std::stringstream text;
  text << in.rdbuf();
  const std::string readme = text.str();
  const std::size_t anchor = readme.find("Defaults (`incline::LocalizerParams`)");
  ASSERT_NE(anchor, std::string::npos);
  const std::size_t begin = readme.find("```yaml\n", anchor) + 8;
  const std::size_t end = readme.find("```", begin);
  LocalizerParams documented =
      parse_localizer_params(readme.substr(begin, end - begin), "README.md");
  LocalizerParams defaults;
  defaults.sources = documented.sources;
  SourceParams laser;  // the first example source spells out every default
  laser.name = "front_laser";
  EXPECT_EQ(localizer_params_yaml(documented), localizer_params_yaml(defaults));
  ASSERT_FALSE(documented.sources.empty());
  documented.sources.resize(1);
  defaults.sources = {laser};
  EXPECT_EQ(localizer_params_yaml(documented), localizer_params_yaml(defaults));
}

TEST(LocalizerConfig, ThePaperExperimentConfigLoads) {
  // bench/configs/paper_house.yaml: the defaults but 300 effective readings
  // per source, for the simulator's sensor names.
  const LocalizerParams p =
      load_localizer_params(std::string(INCLINE_SOURCE_DIR) + "/bench/configs/paper_house.yaml");
  ASSERT_NE(p.source("laser"), nullptr);
  ASSERT_NE(p.source("lidar"), nullptr);
  EXPECT_EQ(p.source("laser")->type, SourceParams::Type::kLaser);
  EXPECT_EQ(p.source("lidar")->type, SourceParams::Type::kPointCloud);
  EXPECT_DOUBLE_EQ(p.source("lidar")->effective_readings, 300.0);
  EXPECT_DOUBLE_EQ(p.init_error_x, 0.3);
  EXPECT_DOUBLE_EQ(p.source("laser")->distance_perception_error,
                   SourceParams{}.distance_perception_error);
  EXPECT_DOUBLE_EQ(p.tilt_search_step_rad, 0.0);
  // paper_house_tilt.yaml: the same plus the tilt search.
  const LocalizerParams t = load_localizer_params(std::string(INCLINE_SOURCE_DIR) +
                                                  "/bench/configs/paper_house_tilt.yaml");
  EXPECT_DOUBLE_EQ(t.tilt_search_step_rad, 0.005);
  EXPECT_DOUBLE_EQ(t.source("lidar")->effective_readings, 300.0);
  // paper_house_interp.yaml: the tilt config plus the interpolated ground, a
  // weaker laser and a shorter lidar range.
  const LocalizerParams i = load_localizer_params(std::string(INCLINE_SOURCE_DIR) +
                                                  "/bench/configs/paper_house_interp.yaml");
  EXPECT_TRUE(i.terrain.interpolate);
  EXPECT_DOUBLE_EQ(i.tilt_search_step_rad, 0.005);
  EXPECT_DOUBLE_EQ(i.source("laser")->effective_readings, 100.0);
  EXPECT_DOUBLE_EQ(i.source("lidar")->max_perception_distance, 20.0);
  EXPECT_DOUBLE_EQ(i.beam_model.incidence_position_sigma_m, 0.0);
  // paper_house_incidence.yaml: the interp config plus the incidence-aware
  // beam model.
  const LocalizerParams c = load_localizer_params(std::string(INCLINE_SOURCE_DIR) +
                                                  "/bench/configs/paper_house_incidence.yaml");
  EXPECT_TRUE(c.terrain.interpolate);
  EXPECT_DOUBLE_EQ(c.tilt_search_step_rad, 0.005);
  EXPECT_DOUBLE_EQ(c.source("laser")->effective_readings, 100.0);
  EXPECT_DOUBLE_EQ(c.source("lidar")->max_perception_distance, 20.0);
  EXPECT_DOUBLE_EQ(c.beam_model.incidence_position_sigma_m, 0.03);
  EXPECT_EQ(c.source("lidar")->max_readings, 0);  // pinned: the whole cloud, as it ran
  EXPECT_DOUBLE_EQ(c.beam_model.incidence_tilt_sigma_rad, 0.02);
}

TEST(LocalizerConfig, DefaultPresetIsTheStructDefaults) {
  LocalizerParams d = preset("default").params;
  d.sources = {preset("default").source("l", SourceParams::Type::kLaser)};
  LocalizerParams plain;
  SourceParams l;
  l.name = "l";
  plain.sources = {l};
  EXPECT_EQ(localizer_params_yaml(d), localizer_params_yaml(plain));
  // Naming it in a file changes nothing.
  const std::string src = "correction_sources:\n  l: {type: laser}\n";
  EXPECT_EQ(localizer_params_yaml(parse_localizer_params("preset: default\n" + src, "a.yaml")),
            localizer_params_yaml(parse_localizer_params(src, "b.yaml")));
}

TEST(LocalizerConfig, APresetSetsTheBaseAndKeysOverrideItInAnyOrder) {
  // The key comes before `preset` in the file and still wins over it.
  const LocalizerParams p = parse_localizer_params(
      "translation_noise: 0.2\npreset: paper\ncorrection_sources:\n"
      "  scan: {type: laser}\n  cloud: {point_step: 4, type: pointcloud}\n",
      "cfg.yaml");
  const Preset& paper = preset("paper");
  EXPECT_DOUBLE_EQ(p.motion.translation_noise, 0.2);
  EXPECT_DOUBLE_EQ(p.motion.rotation_noise, paper.params.motion.rotation_noise);
  EXPECT_DOUBLE_EQ(p.reseed.ess_fraction, 0.0);
  EXPECT_DOUBLE_EQ(p.reseed_rate_hz, 1.0 / 3.0);
  // Each source starts from the preset's settings for its type.
  ASSERT_NE(p.source("scan"), nullptr);
  ASSERT_NE(p.source("cloud"), nullptr);
  EXPECT_DOUBLE_EQ(p.source("scan")->distance_perception_error, 0.15);
  EXPECT_DOUBLE_EQ(p.source("cloud")->distance_perception_error, 0.15);
  EXPECT_DOUBLE_EQ(p.source("cloud")->max_perception_distance, 10.0);
  EXPECT_EQ(p.source("cloud")->point_step, 4);  // set in the file
  EXPECT_EQ(p.source("cloud")->type, SourceParams::Type::kPointCloud);
  // What it writes reads back the same without the preset.
  EXPECT_EQ(localizer_params_yaml(parse_localizer_params(localizer_params_yaml(p), "w.yaml")),
            localizer_params_yaml(p));
}

TEST(LocalizerConfig, AnUnknownPresetNamesTheKnownOnes) {
  const std::string src = "correction_sources:\n  l: {type: laser}\n";
  const std::string e = error_of("preset: fast\n" + src);
  EXPECT_NE(e.find("cfg.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'preset'"), std::string::npos) << e;
  EXPECT_NE(e.find("'fast'"), std::string::npos) << e;
  EXPECT_NE(e.find("default, paper"), std::string::npos) << e;
  EXPECT_NE(error_of("preset: [paper]\n" + src).find("'preset' must be a string"),
            std::string::npos);
}

/// The message of the ConfigError that `--set` assignments throw ("" if none).
std::string override_error(const std::vector<std::string>& sets) {
  LocalizerParams p = parse_localizer_params(kSources, "cfg.yaml");
  try {
    apply_localizer_overrides(p, sets, "--set");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(LocalizerConfig, OverridesSetKeysOverAConfigAndLeaveTheRest) {
  LocalizerParams p = parse_localizer_params("max_particles: 300\n" + kSources, "cfg.yaml");
  apply_localizer_overrides(
      p,
      {"min_particles=50", "backend=octomap", "planar=true",
       "correction_sources.pc_0.max_perception_distance=30", "init_pose={x: 2, yaw: 0.5}"},
      "--set");
  EXPECT_EQ(p.reseed.max_particles, 300U);  // the config's, untouched
  EXPECT_EQ(p.reseed.min_particles, 50U);
  EXPECT_EQ(p.backend, "octomap");
  EXPECT_TRUE(p.terrain.planar);
  ASSERT_EQ(p.sources.size(), 2U);
  EXPECT_DOUBLE_EQ(p.sources[1].max_perception_distance, 30.0);
  EXPECT_EQ(p.sources[1].max_readings, 9000U);                     // the config's
  EXPECT_DOUBLE_EQ(p.sources[0].distance_perception_error, 0.15);  // the other source's
  EXPECT_DOUBLE_EQ(p.init_pose.x(), 2.0);
  // Later assignments win, as a later flag does.
  apply_localizer_overrides(p, {"min_particles=60", "min_particles=70"}, "--set");
  EXPECT_EQ(p.reseed.min_particles, 70U);
}

TEST(LocalizerConfig, ABadOverrideNamesTheKeyAndTheOrigin) {
  auto has = [](const std::string& e, const std::string& part) {
    return e.find(part) != std::string::npos;
  };
  std::string e = override_error({"particles=5"});
  EXPECT_TRUE(has(e, "--set") && has(e, "unknown key 'particles'") && has(e, "max_particles")) << e;
  e = override_error({"max_particles"});
  EXPECT_TRUE(has(e, "'max_particles' is not KEY=VALUE")) << e;
  e = override_error({"=5"});
  EXPECT_TRUE(has(e, "is not KEY=VALUE")) << e;
  e = override_error({"max_particles=lots"});
  EXPECT_TRUE(has(e, "'max_particles' must be an integer")) << e;
  e = override_error({"correction_sources.rear.max_readings=5"});
  EXPECT_TRUE(has(e, "'correction_sources.rear'") && has(e, "front_laser, pc_0")) << e;
  e = override_error({"correction_sources.pc_0.colour=red"});
  EXPECT_TRUE(has(e, "unknown key 'correction_sources.pc_0.colour'")) << e;
  e = override_error({"preset=paper"});
  EXPECT_TRUE(has(e, "'preset' cannot be set here")) << e;
  e = override_error({"max_particles=[1, 2"});
  EXPECT_TRUE(has(e, "'max_particles' has a value that is not YAML")) << e;
  // Each key is fine alone; together they fail the whole's validation.
  e = override_error({"min_particles=500", "max_particles=100"});
  EXPECT_TRUE(has(e, "--set") && has(e, "min_particles")) << e;
  EXPECT_EQ(override_error({"max_particles=400"}), "");
}

TEST(LocalizerConfig, MissingFileIsAnError) {
  try {
    load_localizer_params("/nonexistent/cfg.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cfg.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace incline::mapping
