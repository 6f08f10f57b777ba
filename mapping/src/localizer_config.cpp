#include "incline/mapping/localizer_config.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>


namespace incline::mapping {
namespace {

using Setter = std::function<void(const YAML::Node&)>;

/// Reads typed values and names the key and file when they are wrong.
class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(origin_, "key '" + key + "' " + what);
  }

  double number(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(key, "must be a number");
    if (!std::isfinite(v)) fail(key, "must be finite");
    return v;
  }
  long long integer(const YAML::Node& n, const std::string& key) const {
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) fail(key, "must be an integer");
    return v;
  }
  std::size_t count(const YAML::Node& n, const std::string& key) const {
    const long long v = integer(n, key);
    if (v < 0) fail(key, "must be >= 0");
    return static_cast<std::size_t>(v);
  }
  bool flag(const YAML::Node& n, const std::string& key) const {
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(key, "must be true or false");
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "must be a string");
    return n.Scalar();
  }

  /// Calls the setter of each key of `map`; unknown keys are errors.
  void each(const YAML::Node& map, const std::string& prefix,
            const std::map<std::string, Setter>& setters) const {
    if (!map.IsMap()) fail(prefix.empty() ? "(root)" : prefix, "must be a map of key: value");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      const auto it = setters.find(key);
      if (it == setters.end()) {
        std::string known;
        for (const auto& [k, s] : setters) known += (known.empty() ? "" : ", ") + k;
        throw ConfigError(origin_, "unknown key '" + prefix + key + "' (known: " + known + ")");
      }
      it->second(kv.second);
    }
  }

  [[nodiscard]] const std::string& origin() const { return origin_; }

 private:
  std::string origin_;
};

SourceParams read_source(const Reader& r, const std::string& name, const YAML::Node& node) {
  SourceParams s;
  s.name = name;
  const std::string p = "correction_sources." + name + ".";
  bool typed = false;
  r.each(node, p,
         {{"type",
           [&](const YAML::Node& n) {
             const std::string t = r.text(n, p + "type");
             if (t == "laser") {
               s.type = SourceParams::Type::kLaser;
             } else if (t == "pointcloud") {
               s.type = SourceParams::Type::kPointCloud;
             } else {
               r.fail(p + "type", "must be 'laser' or 'pointcloud' (got '" + t + "')");
             }
             typed = true;
           }},
          {"distance_perception_error",
           [&](const YAML::Node& n) {
             s.distance_perception_error = r.number(n, p + "distance_perception_error");
           }},
          {"max_perception_distance",
           [&](const YAML::Node& n) {
             s.max_perception_distance = r.number(n, p + "max_perception_distance");
           }},
          {"min_perception_distance",
           [&](const YAML::Node& n) {
             s.min_perception_distance = r.number(n, p + "min_perception_distance");
           }},
          {"point_step",
           [&](const YAML::Node& n) {
             const long long v = r.integer(n, p + "point_step");
             if (v < 1 || v > 1000000) r.fail(p + "point_step", "must be in [1, 1000000]");
             s.point_step = static_cast<int>(v);
           }},
          {"effective_readings", [&](const YAML::Node& n) {
             s.effective_readings = r.number(n, p + "effective_readings");
           }}});
  if (!typed) r.fail(p + "type", "is missing ('laser' or 'pointcloud')");
  return s;
}

LocalizerParams read(const Reader& r, const YAML::Node& root) {
  LocalizerParams lp;
  const auto num = [&](double& field, const char* key) {
    return std::pair<const std::string, Setter>{
        key, [&r, &field, key](const YAML::Node& n) { field = r.number(n, key); }};
  };
  const auto cnt = [&](std::size_t& field, const char* key) {
    return std::pair<const std::string, Setter>{
        key, [&r, &field, key](const YAML::Node& n) { field = r.count(n, key); }};
  };
  double x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
  bool pose_given = false;
  std::map<std::string, Setter> setters{
      num(lp.init_error_x, "init_error_x"),
      num(lp.init_error_y, "init_error_y"),
      num(lp.init_error_yaw, "init_error_yaw"),
      num(lp.motion.translation_noise, "translation_noise"),
      num(lp.motion.rotation_noise, "rotation_noise"),
      num(lp.motion.heading_noise_per_m, "heading_noise_per_m"),
      num(lp.motion.odom_scale_error, "odom_scale_error"),
      num(lp.motion.odom_scale_walk, "odom_scale_walk"),
      num(lp.terrain.slope_half_baseline_m, "slope_half_baseline"),
      num(lp.beam_model.likelihood_floor, "likelihood_floor"),
      num(lp.beam_model.hit_threshold_sigmas, "hit_threshold_sigmas"),
      num(lp.beam_model.surface_offset_m, "surface_offset"),
      num(lp.beam_model.incidence_position_sigma_m, "incidence_position_sigma"),
      num(lp.beam_model.incidence_tilt_sigma_rad, "incidence_tilt_sigma"),
      num(lp.reseed.percentage_losers, "reseed_percentage_losers"),
      num(lp.reseed.percentage_winners, "reseed_percentage_winners"),
      num(lp.reseed.noise_xy_m, "reseed_noise_xy"),
      num(lp.reseed.ess_fraction, "reseed_ess_fraction"),
      num(lp.reseed.noise_yaw_rad, "reseed_noise_yaw"),
      num(lp.reseed.low_quality_threshold, "low_quality_threshold"),
      num(lp.reseed.good_quality_threshold, "good_quality_threshold"),
      cnt(lp.reseed.min_particles, "min_particles"),
      cnt(lp.reseed.max_particles, "max_particles"),
      cnt(lp.reseed.particles_step, "particles_step"),
      num(lp.predict_rate_hz, "predict_rate"),
      num(lp.correct_rate_hz, "correct_rate"),
      num(lp.reseed_rate_hz, "reseed_rate"),
      num(lp.max_input_age_s, "max_input_age"),
      num(lp.inclination_window_s, "inclination_window"),
      num(lp.tilt_search_step_rad, "tilt_search_step"),
      {"planar", [&](const YAML::Node& n) { lp.terrain.planar = r.flag(n, "planar"); }},
      {"interpolate_ground",
       [&](const YAML::Node& n) { lp.terrain.interpolate = r.flag(n, "interpolate_ground"); }},
      {"backend", [&](const YAML::Node& n) { lp.backend = r.text(n, "backend"); }},
      {"threads",
       [&](const YAML::Node& n) {
         const long long v = r.integer(n, "threads");
         if (v < 0 || v > 4096) r.fail("threads", "must be in [0, 4096]");
         lp.threads = static_cast<int>(v);
       }},
      {"seed",
       [&](const YAML::Node& n) {
         const long long v = r.integer(n, "seed");
         if (v < 0) r.fail("seed", "must be >= 0");
         lp.seed = static_cast<std::uint64_t>(v);
       }},
      {"reseed_method",
       [&](const YAML::Node& n) {
         const std::string m = r.text(n, "reseed_method");
         if (m == "reseed") {
           lp.reseed.method = ReseedParams::Method::kReseed;
         } else if (m == "low_variance") {
           lp.reseed.method = ReseedParams::Method::kLowVariance;
         } else {
           r.fail("reseed_method", "must be 'reseed' or 'low_variance' (got '" + m + "')");
         }
       }},
      {"init_pose",
       [&](const YAML::Node& n) {
         pose_given = true;
         r.each(n, "init_pose.",
                {{"x", [&](const YAML::Node& v) { x = r.number(v, "init_pose.x"); }},
                 {"y", [&](const YAML::Node& v) { y = r.number(v, "init_pose.y"); }},
                 {"z", [&](const YAML::Node& v) { z = r.number(v, "init_pose.z"); }},
                 {"roll", [&](const YAML::Node& v) { roll = r.number(v, "init_pose.roll"); }},
                 {"pitch", [&](const YAML::Node& v) { pitch = r.number(v, "init_pose.pitch"); }},
                 {"yaw", [&](const YAML::Node& v) { yaw = r.number(v, "init_pose.yaw"); }}});
       }},
      {"correction_sources",
       [&](const YAML::Node& n) {
         if (!n.IsMap()) r.fail("correction_sources", "must map source names to their settings");
         lp.sources.clear();
         for (const auto& kv : n) {
           lp.sources.push_back(read_source(r, kv.first.as<std::string>(), kv.second));
         }
       }},
  };
  r.each(root, "", setters);
  if (pose_given) lp.init_pose = Pose3::from_xyz_rpy(x, y, z, roll, pitch, yaw);
  try {
    lp.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(r.origin(), e.what());
  }
  return lp;
}

}  // namespace

LocalizerParams parse_localizer_params(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin, std::string("invalid YAML: ") + e.what());
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);  // an empty file: all defaults
  return read(Reader(origin), root);
}

LocalizerParams load_localizer_params(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "file not found or unreadable");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_localizer_params(text.str(), path.string());
}

std::string localizer_params_yaml(const LocalizerParams& p) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "seed" << YAML::Value << p.seed;
  out << YAML::Key << "backend" << YAML::Value << p.backend;
  out << YAML::Key << "threads" << YAML::Value << p.threads;
  out << YAML::Key << "max_particles" << YAML::Value << p.reseed.max_particles;
  out << YAML::Key << "min_particles" << YAML::Value << p.reseed.min_particles;
  out << YAML::Key << "particles_step" << YAML::Value << p.reseed.particles_step;
  const Rpy rpy = p.init_pose.rpy();
  out << YAML::Key << "init_pose" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "x" << YAML::Value << p.init_pose.x();
  out << YAML::Key << "y" << YAML::Value << p.init_pose.y();
  out << YAML::Key << "z" << YAML::Value << p.init_pose.z();
  out << YAML::Key << "roll" << YAML::Value << rpy.roll_rad;
  out << YAML::Key << "pitch" << YAML::Value << rpy.pitch_rad;
  out << YAML::Key << "yaw" << YAML::Value << rpy.yaw_rad;
  out << YAML::EndMap;
  const auto kv = [&](const char* key, double v) { out << YAML::Key << key << YAML::Value << v; };
  kv("init_error_x", p.init_error_x);
  kv("init_error_y", p.init_error_y);
  kv("init_error_yaw", p.init_error_yaw);
  kv("translation_noise", p.motion.translation_noise);
  kv("rotation_noise", p.motion.rotation_noise);
  kv("heading_noise_per_m", p.motion.heading_noise_per_m);
  kv("odom_scale_error", p.motion.odom_scale_error);
  kv("odom_scale_walk", p.motion.odom_scale_walk);
  kv("slope_half_baseline", p.terrain.slope_half_baseline_m);
  out << YAML::Key << "planar" << YAML::Value << p.terrain.planar;
  out << YAML::Key << "interpolate_ground" << YAML::Value << p.terrain.interpolate;
  kv("likelihood_floor", p.beam_model.likelihood_floor);
  kv("hit_threshold_sigmas", p.beam_model.hit_threshold_sigmas);
  kv("surface_offset", p.beam_model.surface_offset_m);
  kv("incidence_position_sigma", p.beam_model.incidence_position_sigma_m);
  kv("incidence_tilt_sigma", p.beam_model.incidence_tilt_sigma_rad);
  out << YAML::Key << "reseed_method" << YAML::Value
      << (p.reseed.method == ReseedParams::Method::kReseed ? "reseed" : "low_variance");
  kv("reseed_percentage_losers", p.reseed.percentage_losers);
  kv("reseed_percentage_winners", p.reseed.percentage_winners);
  kv("reseed_noise_xy", p.reseed.noise_xy_m);
  kv("reseed_noise_yaw", p.reseed.noise_yaw_rad);
  kv("reseed_ess_fraction", p.reseed.ess_fraction);
  kv("low_quality_threshold", p.reseed.low_quality_threshold);
  kv("good_quality_threshold", p.reseed.good_quality_threshold);
  kv("predict_rate", p.predict_rate_hz);
  kv("correct_rate", p.correct_rate_hz);
  kv("reseed_rate", p.reseed_rate_hz);
  kv("max_input_age", p.max_input_age_s);
  kv("inclination_window", p.inclination_window_s);
  kv("tilt_search_step", p.tilt_search_step_rad);
  out << YAML::Key << "correction_sources" << YAML::Value << YAML::BeginMap;
  for (const SourceParams& s : p.sources) {
    out << YAML::Key << s.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "type" << YAML::Value
        << (s.type == SourceParams::Type::kLaser ? "laser" : "pointcloud");
    kv("distance_perception_error", s.distance_perception_error);
    kv("max_perception_distance", s.max_perception_distance);
    kv("min_perception_distance", s.min_perception_distance);
    out << YAML::Key << "point_step" << YAML::Value << s.point_step;
    kv("effective_readings", s.effective_readings);
    out << YAML::EndMap;
  }
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace incline::mapping
