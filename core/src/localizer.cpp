#include "incline/core/localizer.hpp"

#include "incline/core/localizer_keys.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace incline {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A global search's coarse round scores with a range sigma of this many
// lattice steps (each later round with half the one before's).
constexpr double kCoarseSigmaSteps = 0.5;
// Periods are compared with this slack so that inputs at exactly the rate
// (0.1 s apart in floating point) are not skipped.
constexpr double kPeriodSlack_s = 1e-6;
// Odometry kept for motion-compensating scans.
constexpr double kOdometryHistory_s = 5.0;
// ... and at most this many samples of it, and of the inclination window
// (1 kHz over the 5 s): odometry or an IMU stamped microseconds apart must
// not grow the history with every input.
constexpr std::size_t kMaxHistorySamples = 5000;

using Clock = std::chrono::steady_clock;

void record(PhaseTime& phase, Clock::time_point t0) {
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  ++phase.count;
  phase.total_s += s;
  phase.last_s = s;
}

void require(bool ok, const std::string& key, const std::string& what) {
  if (!ok) throw std::invalid_argument("parameter '" + key + "' " + what);
}

/// `scans` scored with each source's range sigma at least `sigma_m`: a pose
/// a fraction of a lattice step from the truth still earns its returns (a
/// global search's coarse rounds, where a sharp model would prefer any
/// place whose readings are mostly "no return"). `storage` holds the
/// widened sources the batches point to.
std::vector<SourceBatch> widened(std::vector<SourceBatch> scans, double sigma_m,
                                 std::deque<SourceParams>& storage) {
  for (SourceBatch& b : scans) {
    if (b.source->distance_perception_error >= sigma_m) continue;
    storage.push_back(*b.source);
    storage.back().distance_perception_error = sigma_m;
    b.source = &storage.back();
  }
  return scans;
}

std::string format_s(double t) {
  std::ostringstream os;
  os.precision(6);
  os << std::fixed << t << " s";
  return os.str();
}

/// Effective sample size 1 / sum(w^2) over the particle count.
double effective_fraction(const ParticleSet& particles) {
  double sum_sq = 0.0;
  for (const double w : particles.weights) sum_sq += w * w;
  return sum_sq > 0.0 ? 1.0 / (sum_sq * static_cast<double>(particles.size())) : 1.0;
}

/// Every `stride`-th reading of `batch`.
SourceBatch thinned(const SourceBatch& batch, std::size_t stride, std::size_t first = 0) {
  SourceBatch sparse = batch;
  sparse.readings = {};
  for (std::size_t i = first; i < batch.readings.ranges_m.size(); i += stride) {
    sparse.readings.directions.push_back(batch.readings.directions[i]);
    sparse.readings.ranges_m.push_back(batch.readings.ranges_m[i]);
  }
  return sparse;
}

InputResult rejected(std::string reason) {
  InputResult r;
  r.accepted = false;
  r.reason = std::move(reason);
  return r;
}

}  // namespace

std::size_t initial_particles(const LocalizerParams& p) {
  if (p.init_particles > 0) return p.init_particles;
  const auto cells = [](double sigma, double cell) { return std::ceil(2.0 * sigma / cell); };
  const double lattice =
      cells(p.init_error_x, 0.05) * cells(p.init_error_y, 0.05) * cells(p.init_error_yaw, 0.02);
  const std::size_t least = (p.reseed.min_particles + p.reseed.max_particles) / 2;
  constexpr double kMost = 4000.0;
  return std::max(least, static_cast<std::size_t>(std::min(lattice, kMost)));
}

namespace {

/// Checks each key's value against its rule (localizer_keys.hpp).
struct Checker {
  std::string prefix;
  void number(const std::string& key, double v, const keys::Rule& rule) const {
    require(rule.holds(v), prefix + key, rule.what);
  }
  void count(const std::string& key, std::size_t v, std::size_t lo, std::size_t hi) const {
    require(v >= lo && v <= hi, prefix + key,
            "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  void integer(const std::string& key, int v, int lo, int hi) const {
    require(v >= lo && v <= hi, prefix + key,
            "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  void seed(const std::string& /*key*/, std::uint64_t /*v*/) const {}
  void flag(const std::string& /*key*/, bool /*v*/) const {}
  void text(const std::string& /*key*/, const std::string& /*v*/) const {}
  template <class E, class Names>
  void choice(const std::string& /*key*/, E /*v*/, const Names& /*names*/) const {}
  void pose(const std::string& key, const Pose3& v) const {
    require(v.all_finite(), prefix + key, "must be finite");
  }
  void sources(const std::string& key, const std::vector<SourceParams>& v) const {
    require(!v.empty(), key, "must name at least one source");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const SourceParams& s = v[i];
      require(!s.name.empty(), key, "entries need a name");
      for (std::size_t j = 0; j < i; ++j) {
        require(v[j].name != s.name, key, "names '" + s.name + "' twice");
      }
      Checker source{key + "." + s.name + "."};
      keys::visit_source_keys(s, source);
      require(s.min_perception_distance < s.max_perception_distance,
              source.prefix + "min_perception_distance", "must be in [0, max_perception_distance)");
    }
  }
};

}  // namespace

void LocalizerParams::validate() const {
  Checker check;
  keys::visit_localizer_keys(*this, check);
  // What one key's rule cannot say.
  require(reseed.max_particles >= reseed.min_particles, "max_particles",
          "must be >= min_particles");
  require(reseed.low_quality_threshold <= reseed.good_quality_threshold, "low_quality_threshold",
          "must be <= good_quality_threshold");
  require(recovery.max_radius_m >= recovery.radius_m, "recovery_max_radius",
          "must be >= recovery_radius");
}

const SourceParams* LocalizerParams::source(const std::string& name) const {
  for (const SourceParams& s : sources) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

Localizer::Localizer(LocalizerParams params, const RayCaster& caster, const ElevationMap& ground)
    : params_(std::move(params)),
      caster_(caster),
      ground_(ground),
      corrector_(params_.beam_model),
      odom_scale_(params_.odom_calibration),
      odom_heading_(params_.odom_heading_calibration) {
  params_.validate();
  if (params_.init == LocalizerParams::Init::kGlobal) {
    reset_global();
  } else {
    reset(params_.init_pose);
  }
}

void Localizer::reset_global() {
  Rng rng(params_.seed, 0x9ULL << 60U);
  const Lattice lattice = global_candidates(ground_, params_.recovery, rng);
  start_around(Pose3{}, (params_.reseed.min_particles + params_.reseed.max_particles) / 2);
  // Until the search, a spread over the ground keeps estimate() meaningful
  // (a centre of the map, a large covariance) rather than at the origin.
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    Pose3 p = lattice.poses[static_cast<std::size_t>(rng.uniform() *
                                                     static_cast<double>(lattice.poses.size())) %
                            lattice.poses.size()];
    settle(p);
    particles_.poses[i] = p;
  }
  global_pending_ = true;
  pending_since_.reset();
}

void Localizer::reset(const Pose3& pose) { start_around(pose, initial_particles(params_)); }

void Localizer::start_around(const Pose3& pose, std::size_t n) {
  // More than the reseed keeps: trimmed at the second correction at the
  // latest, not left to cost a wide draw's rays until the period's reseed.
  wide_draw_ = n > params_.reseed.max_particles;
  particles_ = ParticleSet{};
  particles_.resize(n);
  const Rpy rpy = pose.rpy();
  for (std::size_t i = 0; i < n; ++i) {
    Rng rng(params_.seed, (0x1ULL << 60U) ^ i);
    Pose3 p =
        Pose3::from_xyz_rpy(pose.x() + params_.init_error_x * rng.normal(),
                            pose.y() + params_.init_error_y * rng.normal(), pose.z(), rpy.roll_rad,
                            rpy.pitch_rad, rpy.yaw_rad + params_.init_error_yaw * rng.normal());
    settle(p);
    particles_.poses[i] = p;
    particles_.odom_scales[i] = 1.0 + params_.motion.odom_scale_error * rng.normal();
  }
  particles_.set_uniform_weights();
  times_ = PhaseTimes{};
  quality_ = 0.0;
  return_quality_ = 0.0;
  scan_match_ = 0.0;
  returns_ = 0;
  last_correct_s_.assign(params_.sources.size(), kNaN);
  matched_s_.assign(params_.sources.size(), kNaN);
  last_scan_s_.assign(params_.sources.size(), kNaN);
  last_reseed_s_.reset();
  last_slope_s_.reset();
  low_since_.assign(params_.sources.size(), kNaN);
  last_recovery_s_.reset();
  held_.assign(params_.sources.size(), HeldScan{});
  quality_ref_.assign(params_.sources.size(), kNaN);
  quality_fast_.assign(params_.sources.size(), kNaN);
  recovery_attempts_ = 0;
  recoveries_ = 0;
  searches_ = 0;
  global_pending_ = false;
  pending_since_.reset();
  incumbent_.reset();
  calibrated_at_.reset();
  // Odometry stays: the next step is measured from where it was.
  if (!odometry_.empty()) {
    predicted_odom_ = odometry_.back().odom_to_base;
    predicted_stamp_s_ = odometry_.back().stamp_s;
  }
}

void Localizer::search_tilt(const SourceBatch& batch) {
  constexpr int kHalf = 2;            // offsets of -2..2 steps on each axis
  constexpr std::size_t kStride = 4;  // every 4th reading
  const double step = params_.tilt_search_step_rad;
  const double prior_var = 4.0 * step * step;  // a prior std of 2 steps
  const SourceBatch sparse = thinned(batch, kStride);
  const Pose3 mean = estimate().pose;
  std::vector<Eigen::Vector2d> offsets;
  ParticleSet candidates;
  for (int r = -kHalf; r <= kHalf; ++r) {
    for (int p = -kHalf; p <= kHalf; ++p) {
      offsets.emplace_back(r * step, p * step);
      tilt_offset_ = offsets.back();
      Pose3 pose = mean;
      settle(pose);
      candidates.poses.push_back(pose);
    }
  }
  candidates.resize(candidates.poses.size());
  candidates.set_uniform_weights();
  corrector_.correct(candidates, std::span<const SourceBatch>(&sparse, 1), caster_);
  std::size_t best = 0;
  double best_score = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < offsets.size(); ++k) {
    const double score = std::log(std::max(candidates.weights[k], 1e-300)) -
                         offsets[k].squaredNorm() / (2.0 * prior_var);
    if (score > best_score) {
      best_score = score;
      best = k;
    }
  }
  tilt_offset_ = offsets[best];
  for (Pose3& p : particles_.poses) settle(p);
}

std::optional<Rpy> Localizer::measured_attitude() const {
  if (!inclination_) return std::nullopt;
  if (!odometry_.empty() &&
      std::abs(odometry_.back().stamp_s - inclination_->stamp_s) > params_.max_input_age_s) {
    return std::nullopt;
  }
  return Rpy{inclination_->roll_rad + tilt_offset_.x(), inclination_->pitch_rad + tilt_offset_.y(),
             0.0};
}

void Localizer::settle(Pose3& pose) const {
  pose = settle_on_terrain(pose, ground_, params_.terrain, measured_attitude());
}

void Localizer::weigh_by_slope(double stamp_s) {
  if (params_.slope_sigma_rad <= 0.0) return;
  if (last_slope_s_ && stamp_s - *last_slope_s_ < 1.0 / params_.correct_rate_hz - kPeriodSlack_s) {
    return;
  }
  const std::optional<Rpy> measured = measured_attitude();
  if (!measured) return;
  last_slope_s_ = stamp_s;
  // chi^2 of the two angles, capped at 3 std each: a map's step or wall edge
  // makes a slope the robot never stands on. Where the map has no slope the
  // particle gets the mean chi^2 of two degrees of freedom, neither favoured
  // nor ruled out.
  constexpr double kCap = 9.0;
  constexpr double kUnknown = 2.0;
  const double inv_var = 1.0 / (params_.slope_sigma_rad * params_.slope_sigma_rad);
  const std::size_t n = particles_.size();
  std::vector<double> log_w(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Pose3& p = particles_.poses[i];
    double chi2 = kUnknown;
    if (const std::optional<Rpy> expected =
            attitude_from_map(ground_, p.x(), p.y(), p.rpy().yaw_rad, params_.terrain, p.z())) {
      const double dr = measured->roll_rad - expected->roll_rad;
      const double dp = measured->pitch_rad - expected->pitch_rad;
      chi2 = std::min(kCap, (dr * dr + dp * dp) * inv_var);
    }
    log_w[i] = std::log(particles_.weights[i]) - 0.5 * chi2;
  }
  particles_.set_log_weights(log_w);
}

InputResult Localizer::add_odometry(const Odometry& odometry) {
  if (!std::isfinite(odometry.stamp_s)) return rejected("odometry stamp is not finite");
  if (!odometry.odom_to_base.all_finite()) return rejected("odometry pose is not finite");
  // Farther than any robot drives: its steps would lose every digit of the
  // particles' poses (1e300 turned them all into NaN).
  constexpr double kMaxOdometry_m = 1e7;
  if (odometry.odom_to_base.translation().cwiseAbs().maxCoeff() > kMaxOdometry_m) {
    return rejected("odometry position " + std::to_string(odometry.odom_to_base.x()) + ", " +
                    std::to_string(odometry.odom_to_base.y()) + ", " +
                    std::to_string(odometry.odom_to_base.z()) + " m is beyond 1e7 m");
  }
  if (!odometry_.empty() && !(odometry.stamp_s > odometry_.back().stamp_s)) {
    return rejected("odometry out of order: stamp " + format_s(odometry.stamp_s) +
                    " is not after the previous " + format_s(odometry_.back().stamp_s));
  }
  if (!odometry_.empty()) {
    // A step faster than any robot: a glitch, or the odometry frame reset.
    const auto step_m = [&](const Odometry& from) {
      return (odometry.odom_to_base.translation() - from.odom_to_base.translation()).norm();
    };
    const auto too_fast = [&](const Odometry& from) {
      return step_m(from) > params_.max_odometry_speed_mps * (odometry.stamp_s - from.stamp_s);
    };
    if (too_fast(odometry_.back())) {
      if (!jumped_ || too_fast(*jumped_)) {
        const double d = step_m(odometry_.back());
        jumped_ = odometry;
        return rejected("odometry jumps " + std::to_string(d) + " m in " +
                        format_s(odometry.stamp_s - odometry_.back().stamp_s) +
                        " s, faster than max_odometry_speed (" +
                        std::to_string(params_.max_odometry_speed_mps) + " m/s)");
      }
      // Two samples agree on the new place: the odometry frame was reset.
      // The particles stay where they are; steps count from here.
      odometry_.clear();
      odometry_.push_back(*jumped_);
      predicted_odom_ = jumped_->odom_to_base;
      predicted_stamp_s_ = jumped_->stamp_s;
    }
  }
  jumped_.reset();
  odometry_.push_back(odometry);
  while (odometry_.size() > 2 &&
         (odometry_.front().stamp_s < odometry.stamp_s - kOdometryHistory_s ||
          odometry_.size() > kMaxHistorySamples)) {
    odometry_.pop_front();
  }
  InputResult result;
  if (!predicted_odom_) {  // the first odometry: nothing has moved yet
    predicted_odom_ = odometry.odom_to_base;
    predicted_stamp_s_ = odometry.stamp_s;
    stamp_s_ = odometry.stamp_s;
    return result;
  }
  if (odometry.stamp_s - predicted_stamp_s_ >= 1.0 / params_.predict_rate_hz - kPeriodSlack_s) {
    predict_to_latest();
    result.predicted = true;
  }
  return result;
}

void Localizer::predict_to_latest() {
  const Odometry& latest = odometry_.back();
  const auto t0 = Clock::now();
  // Eq. (3): u = odom2bf(t-1)^-1 * odom2bf(t), applied in each particle's frame (Eq. 4),
  // its translation by the calibrated scale, its yaw by the calibrated turn
  // scale and drift (about the base's z at the step's start).
  const Pose3 raw = predicted_odom_->inverse() * latest.odom_to_base;
  const double raw_yaw = raw.yaw();
  const double yaw_fix = odom_heading_.corrected_yaw(raw_yaw, raw.translation().x()) - raw_yaw;
  const Pose3 delta(
      odom_scale_.scale() * raw.translation(),
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_fix, Eigen::Vector3d::UnitZ())) * raw.rotation());
  const std::uint64_t event = predict_events_++;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    Rng rng(params_.seed, (0x3ULL << 60U) ^ (event << 24U) ^ i);
    Pose3 p =
        sample_motion(particles_.poses[i], delta, params_.motion, rng, &particles_.odom_scales[i]);
    settle(p);
    particles_.poses[i] = p;
  }
  predicted_odom_ = latest.odom_to_base;
  predicted_stamp_s_ = latest.stamp_s;
  stamp_s_ = latest.stamp_s;
  record(times_.predict, t0);
}

InputResult Localizer::add_inclination(const Inclination& inclination) {
  if (!std::isfinite(inclination.stamp_s)) return rejected("inclination stamp is not finite");
  if (!std::isfinite(inclination.roll_rad) || !std::isfinite(inclination.pitch_rad)) {
    return rejected("inclination roll/pitch is not finite");
  }
  // A ground robot on its wheels: |roll|, |pitch| <= 90 degrees (100 was
  // accepted and averaged in; degrees passed as radians look like this).
  constexpr double kHalfPi = 1.5707963267948966;
  if (std::abs(inclination.roll_rad) > kHalfPi || std::abs(inclination.pitch_rad) > kHalfPi) {
    return rejected("inclination roll " + std::to_string(inclination.roll_rad) + " / pitch " +
                    std::to_string(inclination.pitch_rad) +
                    " rad is beyond +-pi/2 (radians expected, not degrees)");
  }
  if (inclination_ && !(inclination.stamp_s > inclination_->stamp_s)) {
    return rejected("inclination out of order: stamp " + format_s(inclination.stamp_s) +
                    " is not after the previous " + format_s(inclination_->stamp_s));
  }
  inclinations_.push_back(inclination);
  while (inclinations_.front().stamp_s < inclination.stamp_s - params_.inclination_window_s ||
         inclinations_.size() > kMaxHistorySamples) {
    inclinations_.pop_front();
  }
  Inclination mean{inclination.stamp_s, 0.0, 0.0};
  for (const Inclination& i : inclinations_) {
    mean.roll_rad += i.roll_rad;
    mean.pitch_rad += i.pitch_rad;
  }
  mean.roll_rad /= static_cast<double>(inclinations_.size());
  mean.pitch_rad /= static_cast<double>(inclinations_.size());
  inclination_ = mean;
  tilt_offset_.setZero();  // a new sample: its error is not the last one's
  return {};
}

const SourceParams& Localizer::checked_source(const std::string& name,
                                              SourceParams::Type type) const {
  const SourceParams* s = params_.source(name);
  if (s == nullptr) {
    std::string known;
    for (const SourceParams& p : params_.sources) known += (known.empty() ? "" : ", ") + p.name;
    throw std::invalid_argument("unknown sensor '" + name + "' (configured sources: " + known +
                                ")");
  }
  if (s->type != type) {
    throw std::invalid_argument("sensor '" + name + "' is configured as a " +
                                (s->type == SourceParams::Type::kLaser ? "laser" : "pointcloud") +
                                ", not a " +
                                (type == SourceParams::Type::kLaser ? "laser" : "pointcloud"));
  }
  return *s;
}

InputResult Localizer::add_scan(const Scan2D& scan, const Pose3& base_to_sensor) {
  const SourceParams& source = checked_source(scan.sensor, SourceParams::Type::kLaser);
  if (scan.ranges_m.empty()) return rejected("scan of '" + scan.sensor + "' is empty");
  if (!std::isfinite(scan.angle_min_rad) || !std::isfinite(scan.angle_increment_rad) ||
      !std::isfinite(scan.range_min_m) || !(scan.range_max_m > 0.0F)) {
    return rejected("scan of '" + scan.sensor + "' has non-finite angles or range limits");
  }
  SourceBatch batch;
  batch.source = &source;
  batch.base_to_sensor = base_to_sensor;
  batch.readings = select_readings(scan, source, batch.max_range_m);
  return correct(std::move(batch), scan.stamp_s,
                 static_cast<std::size_t>(&source - params_.sources.data()));
}

InputResult Localizer::add_cloud(const PointCloud& cloud, const Pose3& base_to_sensor) {
  const SourceParams& source = checked_source(cloud.sensor, SourceParams::Type::kPointCloud);
  if (cloud.points.empty()) return rejected("point cloud of '" + cloud.sensor + "' is empty");
  SourceBatch batch;
  batch.source = &source;
  batch.base_to_sensor = base_to_sensor;
  batch.readings = select_readings(cloud, source, batch.max_range_m);
  return correct(std::move(batch), cloud.stamp_s,
                 static_cast<std::size_t>(&source - params_.sources.data()));
}

std::optional<Pose3> Localizer::odometry_at(double stamp_s) const {
  if (odometry_.empty()) return std::nullopt;
  if (stamp_s >= odometry_.back().stamp_s) return odometry_.back().odom_to_base;
  if (stamp_s <= odometry_.front().stamp_s) return odometry_.front().odom_to_base;
  std::size_t hi = 1;
  while (odometry_[hi].stamp_s < stamp_s) ++hi;
  const Odometry& a = odometry_[hi - 1];
  const Odometry& b = odometry_[hi];
  const double s = (stamp_s - a.stamp_s) / (b.stamp_s - a.stamp_s);
  return a.odom_to_base.interpolate(b.odom_to_base, s);
}

InputResult Localizer::correct(SourceBatch batch, double stamp_s, std::size_t source_index) {
  const std::string& name = batch.source->name;
  if (!std::isfinite(stamp_s)) return rejected("stamp of '" + name + "' is not finite");
  if (!batch.base_to_sensor.all_finite()) {
    return rejected("extrinsic base -> '" + name + "' is not finite");
  }
  if (const double prev = last_scan_s_[source_index]; !std::isnan(prev) && !(stamp_s > prev)) {
    return rejected("'" + name + "' out of order: stamp " + format_s(stamp_s) +
                    " is not after its previous " + format_s(prev));
  }
  if (!odometry_.empty()) {
    const double latest = odometry_.back().stamp_s;
    if (stamp_s < latest - params_.max_input_age_s) {
      return rejected("'" + name + "' at " + format_s(stamp_s) + " is too old: odometry is at " +
                      format_s(latest) + " (max_input_age " + format_s(params_.max_input_age_s) +
                      ")");
    }
    if (stamp_s > latest + params_.max_input_age_s) {
      return rejected("'" + name + "' at " + format_s(stamp_s) +
                      " is ahead of the latest odometry at " + format_s(latest) +
                      " by more than max_input_age");
    }
  }
  last_scan_s_[source_index] = stamp_s;
  if (batch.readings.ranges_m.empty()) {
    return rejected("'" + name + "' at " + format_s(stamp_s) +
                    " has no usable reading (all NaN, too near or at the origin)");
  }
  InputResult result;
  if (const double prev = last_correct_s_[source_index];
      !std::isnan(prev) && stamp_s - prev < 1.0 / params_.correct_rate_hz - kPeriodSlack_s) {
    result.reason = "skipped: '" + name + "' corrected less than 1/correct_rate ago";
    return result;
  }
  if (predicted_odom_ && !odometry_.empty() && predicted_stamp_s_ < odometry_.back().stamp_s) {
    predict_to_latest();
    result.predicted = true;
  }
  // The particles are at the latest odometry; the scan was taken where the
  // odometry says the base was at its stamp.
  if (const std::optional<Pose3> then = odometry_at(stamp_s); then && predicted_odom_) {
    batch.base_to_sensor = predicted_odom_->inverse() * *then * batch.base_to_sensor;
  }
  const auto t0 = Clock::now();
  if (params_.tilt_search_step_rad > 0.0 && inclination_) search_tilt(batch);
  if (params_.min_scan_match > 0.0) held_weights_ = particles_.weights;
  const CorrectionStats stats =
      corrector_.correct(particles_, std::span<const SourceBatch>(&batch, 1), caster_);
  if (params_.min_scan_match > 0.0 && stats.returns > 0 &&
      stats.best_return_fraction < params_.min_scan_match &&
      another_source_matches(source_index, stamp_s)) {
    particles_.weights = held_weights_;
  }
  matched_s_[source_index] = stats.best_return_fraction >= params_.min_scan_match ? stamp_s : kNaN;
  weigh_by_slope(stamp_s);
  record(times_.correct, t0);
  quality_ = stats.quality;
  return_quality_ = stats.return_quality;
  scan_match_ = stats.best_return_fraction;
  returns_ = stats.returns;
  last_rays_ = stats.rays;
  last_correct_s_[source_index] = stamp_s;
  result.corrected = true;

  if (!last_reseed_s_) {
    last_reseed_s_ = stamp_s;
  } else if (stamp_s - *last_reseed_s_ >= 1.0 / params_.reseed_rate_hz - kPeriodSlack_s ||
             effective_fraction(particles_) < params_.reseed.ess_fraction || wide_draw_) {
    const auto t1 = Clock::now();
    const std::size_t count = adapted_count(particles_.size(), quality_, params_.reseed);
    renew_by_mode(count, reseed_events_++);
    for (Pose3& p : particles_.poses) settle(p);
    record(times_.reseed, t1);
    last_reseed_s_ = stamp_s;
    wide_draw_ = false;
    result.reseeded = true;
  }
  if (params_.recovery.enabled || global_pending_) {
    const std::size_t n = batch.readings.ranges_m.size();
    HeldScan& held = held_[source_index];
    // Twice what a search scores: it searches on one half and judges on
    // the other (recover()).
    held.batch = thinned(batch, std::max<std::size_t>(1, n / (2 * params_.recovery.readings)));
    held.odom = predicted_odom_.value_or(Pose3{});
    held.stamp_s = stamp_s;
  }
  if (global_pending_) {
    // The search waits for every source's scan, or 0.5 s of scans.
    if (!pending_since_) pending_since_ = stamp_s;
    const bool all = std::all_of(held_.begin(), held_.end(), [&](const HeldScan& h) {
      return stamp_s - h.stamp_s <= params_.max_input_age_s;
    });
    if (all || stamp_s - *pending_since_ >= 0.5 - kPeriodSlack_s) {
      const auto t1 = Clock::now();
      search_globally(stamp_s);
      record(times_.recover, t1);
      global_pending_ = false;
      ++recoveries_;
      ++searches_;
      result.recovered = true;
    }
    hold_estimate();
    calibrated_at_.reset();
    return result;
  }
  // After the reseed: the candidates meet the next scan before any reseed.
  result.recovered = maybe_recover(source_index, stamp_s, batch.readings.ranges_m.size());
  hold_estimate();
  calibrate_odometry(result.recovered);
  return result;
}

bool Localizer::another_source_matches(std::size_t source_index, double stamp_s) const {
  for (std::size_t j = 0; j < matched_s_.size(); ++j) {
    if (j != source_index && stamp_s - matched_s_[j] <= params_.max_input_age_s) return true;
  }
  return false;
}

void Localizer::calibrate_odometry(bool recovered) {
  if ((!odom_scale_.enabled() && !odom_heading_.enabled()) || !predicted_odom_) return;
  const PoseEstimate now = estimate();
  if (recovered || !now.confident) {
    calibrated_at_.reset();
    return;
  }
  if (calibrated_at_) {
    // Forward travel of each in its base frame at the step's start.
    const Pose3 estimate_step = calibrated_at_->first.inverse() * now.pose;
    const Pose3 odometry_step = calibrated_at_->second.inverse() * *predicted_odom_;
    (void)odom_scale_.add(estimate_step.translation().x(), odometry_step.translation().x());
    (void)odom_heading_.add(estimate_step.yaw(), odometry_step.yaw(),
                            odometry_step.translation().x());
  }
  calibrated_at_.emplace(now.pose, *predicted_odom_);
}

std::optional<std::size_t> Localizer::incumbent_mode(const std::vector<Mode>& all) const {
  if (!incumbent_ || all.empty()) return std::nullopt;
  // Where the incumbent is now: moved as the odometry since.
  const Pose3 now = predicted_odom_
                        ? incumbent_->first * incumbent_->second.inverse() * *predicted_odom_
                        : incumbent_->first;
  for (std::size_t k = 0; k < all.size(); ++k) {
    const Pose3& p = all[k].estimate.pose;
    if ((p.translation() - now.translation()).head<2>().norm() < kModeRadius_m &&
        std::abs(wrap_angle(p.yaw() - now.yaw())) < kModeYaw_rad) {
      return all[k].weight * kSwitchOdds >= all.front().weight ? std::optional(k) : std::nullopt;
    }
  }
  return std::nullopt;
}

void Localizer::hold_estimate() {
  // Held from a recovery's injection until the competition is decided:
  // the incumbent has lost (under a tenth of the heaviest) or won (nearly
  // all the weight).
  if (!incumbent_) return;
  const std::vector<Mode> all = modes();
  const std::optional<std::size_t> k = incumbent_mode(all);
  if (!k || all[*k].weight >= kConfidentWeight) {
    incumbent_.reset();
  } else {
    incumbent_.emplace(all[*k].estimate.pose, predicted_odom_.value_or(Pose3{}));
  }
}

void Localizer::renew_by_mode(std::size_t count, std::uint64_t event) {
  // Modes lighter than this are let go (a likelihood ratio of about e^-9
  // to the rest: the scans have told them apart); at most this many are
  // kept, each with a tenth of the count or half of min_particles at least.
  constexpr double kMinWeight = 1e-4;
  constexpr std::size_t kMaxModes = 8;
  const std::size_t least = std::max<std::size_t>(count / 10, params_.reseed.min_particles / 2);
  std::vector<Mode> all = modes();
  std::erase_if(all, [](const Mode& m) { return m.weight < kMinWeight; });
  if (all.size() > kMaxModes) all.resize(kMaxModes);
  if (all.size() <= 1) {
    renew(particles_, count, params_.reseed, params_.seed, event << 4U);
    return;
  }
  // Each mode renewed on its own, its share of the count as of its weight:
  // one reseed over all would copy the few best, all from one of them.
  double total = 0.0;
  for (const Mode& m : all) total += m.weight;
  ParticleSet next;
  std::size_t given = 0;
  for (std::size_t k = 0; k < all.size(); ++k) {
    const std::size_t share =
        k + 1 == all.size() ? std::max<std::size_t>(least, count > given ? count - given : 0)
                            : std::max<std::size_t>(
                                  least, static_cast<std::size_t>(std::lround(
                                             static_cast<double>(count) * all[k].weight / total)));
    ParticleSet part;
    for (const std::size_t i : all[k].members) {
      part.poses.push_back(particles_.poses[i]);
      part.weights.push_back(particles_.weights[i]);
      part.odom_scales.push_back(particles_.odom_scales[i]);
    }
    part.resize(part.poses.size());
    renew(part, share, params_.reseed, params_.seed, (event << 4U) | k);
    for (std::size_t i = 0; i < part.size(); ++i) {
      next.poses.push_back(part.poses[i]);
      next.odom_scales.push_back(part.odom_scales[i]);
    }
    given += share;
  }
  next.resize(next.poses.size());
  next.set_uniform_weights();
  particles_ = std::move(next);
}

bool Localizer::maybe_recover(std::size_t source_index, double stamp_s, std::size_t readings) {
  // Two averages of each source's quality: a fast one (about 0.3 s) that
  // smooths one scan's luck, and a reference that rises to a better quality
  // within about 0.5 s and falls over about 5 s, so that a lasting change of
  // the surroundings becomes the new normal while a kidnap does not.
  constexpr double kFast_s = 0.3, kRise_s = 0.5, kFall_s = 5.0;
  const RecoveryParams& rp = params_.recovery;
  if (!rp.enabled || readings < rp.min_readings) return false;
  const auto alpha = [&](double tau_s) {
    return std::min(1.0, 1.0 / (params_.correct_rate_hz * tau_s));
  };
  double& fast = quality_fast_[source_index];
  double& ref = quality_ref_[source_index];
  fast = std::isnan(fast) ? quality_ : fast + alpha(kFast_s) * (quality_ - fast);
  const bool low = quality_ < params_.reseed.low_quality_threshold ||
                   (!std::isnan(ref) && fast < rp.quality_drop * ref);
  if (std::isnan(ref)) {
    ref = quality_;
  } else {
    ref += alpha(quality_ > ref ? kRise_s : kFall_s) * (quality_ - ref);
  }
  // One source reading badly for `after_s` is enough: a 2D laser that no
  // longer matches its walls while the 3D lidar still matches the ground.
  double& since = low_since_[source_index];
  if (!low) {
    since = kNaN;
    if (std::all_of(low_since_.begin(), low_since_.end(), [](double v) { return std::isnan(v); })) {
      recovery_attempts_ = 0;
    }
    return false;
  }
  if (std::isnan(since)) since = stamp_s;
  if (stamp_s - since < rp.after_s - kPeriodSlack_s) return false;
  if (last_recovery_s_ && stamp_s - *last_recovery_s_ < recovery_gap_s() - kPeriodSlack_s) {
    return false;
  }
  // Hard: even the smoothed quality is under the threshold; soft: only
  // fallen against the reference, which a change of the surroundings does
  // too, so the search's answer must beat the current hypothesis clearly.
  const bool hard = fast < params_.reseed.low_quality_threshold;
  const auto t0 = Clock::now();
  const std::optional<bool> searched = recover(stamp_s, hard);
  if (!searched) return false;  // too few readings to judge a place by
  const bool adopted = *searched;
  record(times_.recover, t0);
  last_recovery_s_ = stamp_s;
  ++recovery_attempts_;
  ++searches_;
  if (adopted) ++recoveries_;
  return adopted;
}

namespace {

/// The search disc's radius at attempt `attempt` (0: the first since the
/// quality was last good): `radius_m`, doubled at each attempt.
double disc_radius(const RecoveryParams& rp, int attempt) {
  return rp.radius_m * std::pow(2.0, std::min(attempt, 30));
}

/// Whether attempt `attempt`'s disc is past `max_radius_m` (a hard search
/// then covers the map).
bool past_widest_disc(const RecoveryParams& rp, int attempt) {
  return disc_radius(rp, attempt) > rp.max_radius_m * (1.0 + 1e-9);
}

}  // namespace

double Localizer::recovery_gap_s() const {
  // The attempts that widen the search (radius, 2 radius, ... up to
  // max_radius) come `after_s` apart; each one past them, at the largest
  // radius or over the whole map, having found nothing, waits twice as long
  // as the one before, up to 16 after_s: a robot carried out of its map
  // must not spend every correction searching for itself.
  constexpr int kMaxDoublings = 4;
  const RecoveryParams& rp = params_.recovery;
  int widening = 0;
  while (widening < 30 && !past_widest_disc(rp, widening)) ++widening;
  const int past = std::clamp(recovery_attempts_ - widening, 0, kMaxDoublings);
  return rp.after_s * std::pow(2.0, past);
}

std::vector<SourceBatch> Localizer::held_scans(double stamp_s, std::size_t readings,
                                               bool other_half) const {
  std::vector<SourceBatch> batches;
  for (const HeldScan& held : held_) {
    const std::size_t n = held.batch.readings.ranges_m.size();
    if (n == 0 || stamp_s - held.stamp_s > params_.max_input_age_s) continue;
    // At least every other reading, so that the half a search scores and
    // the half that judges it never share one: a short scan (the Neato
    // bag's 21 of 361) would otherwise judge the best of thousands of poses
    // on the very readings that chose it.
    const std::size_t stride = std::max<std::size_t>(2, n / readings);
    SourceBatch b = thinned(held.batch, stride, other_half ? stride / 2 : 0);
    // Seen from where the particles are now.
    if (predicted_odom_)
      b.base_to_sensor = predicted_odom_->inverse() * held.odom * b.base_to_sensor;
    batches.push_back(std::move(b));
  }
  return batches;
}

ParticleSet Localizer::search(ParticleSet pool, const std::vector<SourceBatch>& coarse,
                              const std::vector<SourceBatch>& fine, const Lattice& lattice,
                              std::span<const SearchRound> rounds, Rng& rng) {
  pool.resize(pool.poses.size());
  pool.set_uniform_weights();
  corrector_.correct(pool, coarse, caster_);
  double spread = 0.5;  // of a lattice step, the first round's jitter
  for (const SearchRound& round : rounds) {
    const std::vector<std::size_t> ranked = heaviest_first(pool);
    ParticleSet next;
    for (std::size_t k = 0; k < std::min(round.keep, ranked.size()); ++k) {
      const Pose3& parent = pool.poses[ranked[k]];
      const double scale = pool.odom_scales[ranked[k]];
      (void)spawn(next, parent, scale, round.copies, spread, lattice, rng);
    }
    next.resize(next.poses.size());
    next.set_uniform_weights();
    corrector_.correct(next, fine, caster_);
    pool = std::move(next);
    spread *= 0.5;
  }
  return pool;
}

std::size_t Localizer::spawn(ParticleSet& next, const Pose3& parent, double scale,
                             std::size_t copies, double spread, const Lattice& lattice,
                             Rng& rng) const {
  const std::size_t first = next.poses.size();
  next.poses.push_back(parent);
  next.odom_scales.push_back(scale);
  const Rpy rpy = parent.rpy();
  for (std::size_t c = 0; c < copies; ++c) {
    Pose3 p = Pose3::from_xyz_rpy(parent.x() + spread * lattice.step_m * rng.normal(),
                                  parent.y() + spread * lattice.step_m * rng.normal(), parent.z(),
                                  rpy.roll_rad, rpy.pitch_rad,
                                  rpy.yaw_rad + spread * lattice.yaw_step_rad * rng.normal());
    if (ground_.ground_near(p.x(), p.y(), p.z()).status != GroundStatus::kTraversable) continue;
    settle(p);
    next.poses.push_back(p);
    next.odom_scales.push_back(scale);
  }
  return first;
}

ParticleSet Localizer::refine_places(const ParticleSet& pool,
                                     std::span<const std::vector<SourceBatch>> rounds,
                                     const Lattice& lattice, double spread, Rng& rng) {
  constexpr std::size_t kPlaces = 16, kParents = 8, kCopies = 8;
  // Each place: its poses, heaviest first (indices into `current`).
  std::vector<Mode> found = incline::modes(pool);
  std::stable_sort(found.begin(), found.end(), [&](const Mode& a, const Mode& b) {
    return pool.weights[a.members.front()] > pool.weights[b.members.front()];
  });
  found.resize(std::min(found.size(), kPlaces));
  std::vector<std::vector<std::size_t>> places;
  for (const Mode& m : found) places.push_back(m.members);
  ParticleSet current = pool;
  for (const std::vector<SourceBatch>& scans : rounds) {
    ParticleSet next;
    std::vector<std::vector<std::size_t>> next_places(places.size());
    for (std::size_t k = 0; k < places.size(); ++k) {
      const std::size_t parents = std::min(kParents, places[k].size());
      for (std::size_t j = 0; j < parents; ++j) {
        const std::size_t i = places[k][j];
        const Pose3& parent = current.poses[i];
        const double scale = current.odom_scales[i];
        const std::size_t first = spawn(next, parent, scale, kCopies, spread, lattice, rng);
        for (std::size_t n = first; n < next.poses.size(); ++n) next_places[k].push_back(n);
      }
    }
    next.resize(next.poses.size());
    next.set_uniform_weights();
    corrector_.correct(next, scans, caster_);
    for (std::vector<std::size_t>& members : next_places) {
      std::stable_sort(members.begin(), members.end(), [&](std::size_t a, std::size_t b) {
        return next.weights[a] > next.weights[b];
      });
    }
    current = std::move(next);
    places = std::move(next_places);
    spread *= 0.5;
  }
  return current;
}

void Localizer::adopt_best(const ParticleSet& pool, std::size_t count) {
  const std::vector<std::size_t> best = heaviest_first(pool);
  const std::size_t n = std::min(count, best.size());
  ParticleSet next;
  double total = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    next.poses.push_back(pool.poses[best[k]]);
    next.odom_scales.push_back(pool.odom_scales[best[k]]);
    next.weights.push_back(pool.weights[best[k]]);
    total += pool.weights[best[k]];
  }
  next.resize(n);
  for (double& w : next.weights) w = total > 0.0 ? w / total : 1.0 / static_cast<double>(n);
  particles_ = std::move(next);
}

std::optional<bool> Localizer::recover(double stamp_s, bool hard) {
  const RecoveryParams& rp = params_.recovery;
  const bool global = past_widest_disc(rp, recovery_attempts_) && hard && ground_.extent();
  const double radius = std::min(disc_radius(rp, recovery_attempts_), rp.max_radius_m);
  const std::size_t readings = hard ? rp.readings : std::max<std::size_t>(1, rp.readings / 4);
  const std::vector<SourceBatch> scans = held_scans(stamp_s, readings);
  // The readings that judge what the search finds: fewer than
  // `recovery_min_readings` of them (a scan of 21, as the Neato bag's, keeps
  // 10) cannot tell a place from chance, so nothing is searched for.
  const std::vector<SourceBatch> verdict = held_scans(stamp_s, readings, true);
  std::size_t judging = 0;
  for (const SourceBatch& b : verdict) judging += b.readings.ranges_m.size();
  if (judging < rp.min_readings) return std::nullopt;
  const std::vector<std::size_t> order = heaviest_first(particles_);
  const Pose3 centre = particles_.poses[order.front()];
  ParticleSet found;
  std::size_t candidates = 0;
  if (global) {
    found = global_search(stamp_s, candidates);  // the discs found nothing: the whole map
  } else {
    // The odometry's scale error is the robot's, not the place's:
    // candidates take the best particle's guess of it.
    const double scale = particles_.odom_scales[order.front()];
    Rng rng(params_.seed, (0x7ULL << 60U) ^ (recovery_events_++ << 24U));
    // A soft search only has to show whether anything away from the
    // current best is clearly better: a quarter of the poses and readings.
    RecoveryParams lattice_params = rp;
    if (!hard) lattice_params.max_candidates = std::max<std::size_t>(1, rp.max_candidates / 4);
    const Lattice lattice = disc_candidates(centre, radius, lattice_params, rng);
    ParticleSet pool;
    for (Pose3 p : lattice.poses) {
      if (ground_.ground_near(p.x(), p.y(), p.z()).status != GroundStatus::kTraversable) continue;
      settle(p);
      pool.poses.push_back(p);
      pool.odom_scales.push_back(scale);
    }
    candidates = pool.size();
    const std::array<SearchRound, 1> rounds{{{hard ? 64U : 16U, 16}}};
    found = search(std::move(pool), scans, scans, lattice, rounds, rng);
  }
  // The verdict: the found poses and the current particles scored together
  // on the same scans, so that their weights compare, and on the held
  // readings the search did not see: the best of thousands of poses on the
  // readings that chose it fits them better than it fits the place.
  constexpr double kNear_m = 0.5, kNear_rad = 0.25;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    found.poses.push_back(particles_.poses[i]);
    found.odom_scales.push_back(particles_.odom_scales[i]);
  }
  found.resize(found.poses.size());
  found.set_uniform_weights();
  corrector_.correct(found, verdict, caster_);
  const auto near = [&](const Pose3& p) {
    return (p.translation() - centre.translation()).head<2>().norm() < kNear_m &&
           std::abs(wrap_angle(p.yaw() - centre.yaw())) < kNear_rad;
  };
  std::size_t best = 0;
  double best_near = 0.0;
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (found.weights[i] > found.weights[best]) best = i;
    if (near(found.poses[i])) best_near = std::max(best_near, found.weights[i]);
  }
  // Bayes: the odds of a kidnap to one of the candidates against staying
  // put are 1/candidates of those of a kidnap at all, e^-margin: the more
  // places a search tries, the more one of them fits a short scan by chance.
  // A soft search's reason (a drop against the reference) a change of the
  // surroundings gives too: it needs a larger margin.
  constexpr double kSoftMargin = 10.0;
  const double margin = (hard ? rp.margin : std::max(kSoftMargin, rp.margin)) +
                        std::log(static_cast<double>(std::max<std::size_t>(1, candidates)));
  // And a place found must explain the scans nearly as well as the filter
  // did before (0.7 times the sources' mean reference quality, and the low
  // threshold at least), not only better than a poor current fit: where the
  // map tells places apart badly (a coarse voxel map seen by a 2D laser) a
  // stretch of poor fits at the true place would otherwise send the robot
  // to another poor fit 7 to 60 m away. The reference is taken at the
  // episode's first search: it falls while the quality stays low.
  if (recovery_attempts_ == 0) {
    double sum = 0.0;
    int sources = 0;
    for (const double q : quality_ref_) {
      if (!std::isnan(q)) {
        sum += q;
        ++sources;
      }
    }
    episode_reference_ = sources > 0 ? sum / sources : 0.0;
  }
  // A single pose a little off the lattice fits fewer readings than the
  // converged filter (a kidnap on the paper world: 0.56 against 0.74).
  constexpr double kFoundFraction = 0.7;
  const double needed =
      std::max(params_.reseed.low_quality_threshold, kFoundFraction * episode_reference_);
  const double found_quality =
      found.possible_hits[best] > 0.0F
          ? static_cast<double>(found.hits[best] / found.possible_hits[best])
          : 0.0;
  if (near(found.poses[best]) || found_quality < needed ||
      (best_near > 0.0 && std::log(found.weights[best] / best_near) < margin)) {
    return false;  // the current hypothesis stands
  }
  // The found place joins as a second hypothesis rather than replacing the
  // first: on a scan of a few readings a wrong place can win one search by
  // chance, and only the next scans tell. It starts at a third of the
  // weight (the current one keeps the estimate until a scan prefers the
  // other); the reseed keeps both modes until one falls under 1e-4. After
  // a kidnap the next correction alone decides. Only poses that beat the
  // current hypothesis by the margin themselves join: a global search's
  // other places were never judged, and each one let in is one more chance
  // for a short scan to fit a wrong place (the Neato bag: a place 2 m off,
  // let in beside the winner, took the estimate on the next scan).
  std::vector<std::size_t> newcomers;
  for (const std::size_t i : heaviest_first(found)) {
    if (newcomers.size() == (global ? params_.reseed.max_particles : particles_.size())) break;
    if (near(found.poses[i])) continue;
    if (best_near > 0.0 && std::log(found.weights[i] / best_near) < margin) break;
    newcomers.push_back(i);
  }
  constexpr double kNewcomerShare = 1.0 / 3.0;
  incumbent_.emplace(estimate().pose, predicted_odom_.value_or(Pose3{}));
  ParticleSet next = particles_;
  double kept = 0.0, added = 0.0;
  for (const double w : next.weights) kept += w;
  for (const std::size_t i : newcomers) added += found.weights[i];
  for (double& w : next.weights) w *= (1.0 - kNewcomerShare) / kept;
  for (const std::size_t i : newcomers) {
    next.poses.push_back(found.poses[i]);
    next.odom_scales.push_back(found.odom_scales[i]);
    next.weights.push_back(kNewcomerShare * found.weights[i] / added);
  }
  next.resize(next.poses.size());
  particles_ = std::move(next);
  return true;
}

ParticleSet Localizer::global_search(double stamp_s, std::size_t& candidates) {
  const RecoveryParams& rp = params_.recovery;
  // The coarse round on the point clouds when there are any: a 3D scan
  // tells places apart at a lattice step where a 2D one, much of it "no
  // return" in the open or the ground on a slope, misleads (the built-in
  // world, seed 300: 3D alone converged at once, 2D + 3D after 21 s, and
  // at once with this).
  const auto clouds_only = [](std::vector<SourceBatch> scans) {
    if (std::any_of(scans.begin(), scans.end(), [](const SourceBatch& b) {
          return b.source->type == SourceParams::Type::kPointCloud;
        })) {
      std::erase_if(scans, [](const SourceBatch& b) {
        return b.source->type != SourceParams::Type::kPointCloud;
      });
    }
    return scans;
  };
  const std::vector<SourceBatch> coarse = clouds_only(held_scans(stamp_s, rp.global_readings));
  const std::vector<SourceBatch> fine = held_scans(stamp_s, rp.readings);
  const double scale = particles_.odom_scales.empty() ? 1.0 : particles_.odom_scales.front();
  Rng rng(params_.seed, (0x8ULL << 60U) ^ (recovery_events_++ << 24U));
  const Lattice lattice = global_candidates(ground_, rp, rng);
  ParticleSet pool;
  pool.poses.reserve(lattice.poses.size());
  for (Pose3 p : lattice.poses) {
    settle(p);
    pool.poses.push_back(p);
  }
  pool.odom_scales.assign(pool.poses.size(), scale);
  candidates = pool.size();
  // Coarse to fine: the best 1 % (at least 256) each spread into 4 on the
  // finer scan, then the best places each refined to its own best fit.
  // Each round scores with a range sigma of half its spread (a sharp
  // model is kept for the last), so that a pose a fraction of a step off
  // the truth still earns its returns.
  const std::size_t keep = std::max<std::size_t>(256, pool.size() / 100);
  const std::array<SearchRound, 1> rounds{{{keep, 4}}};
  std::deque<SourceParams> storage;
  const double step = lattice.step_m;
  const ParticleSet first =
      search(std::move(pool), widened(coarse, kCoarseSigmaSteps * step, storage),
             widened(fine, 0.5 * kCoarseSigmaSteps * step, storage), lattice, rounds, rng);
  const std::array<std::vector<SourceBatch>, 3> place_rounds{
      widened(fine, 0.25 * kCoarseSigmaSteps * step, storage),
      widened(fine, 0.125 * kCoarseSigmaSteps * step, storage), fine};
  return refine_places(first, place_rounds, lattice, 0.25, rng);
}

void Localizer::search_globally(double stamp_s) {
  std::size_t candidates = 0;
  adopt_best(global_search(stamp_s, candidates), params_.reseed.max_particles);
}

PoseEstimate Localizer::estimate() const { return estimate(modes()); }

PoseEstimate Localizer::estimate(const std::vector<Mode>& all) const {
  const std::size_t reported = incumbent_mode(all).value_or(0);
  PoseEstimate e = all.empty() ? PoseEstimate{} : all[reported].estimate;
  e.quality = quality_;
  e.return_quality = return_quality_;
  e.scan_match = scan_match_;
  const double good = params_.reseed.good_quality_threshold;
  e.confident = !all.empty() && !incumbent_ && all[reported].weight >= kConfidentWeight &&
                quality_ > good && return_quality_ > good &&
                returns_ >= params_.recovery.min_readings;
  return e;
}

std::vector<Mode> Localizer::modes() const { return incline::modes(particles_); }

}  // namespace incline
