#include "incline/eval/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace incline::eval {

Replay replay(const Run& run, const ScanSource& scans, const RayCaster& caster,
              const ElevationMap& ground, const LocalizerParams& params,
              const std::function<void(double)>& progress) {
  using Clock = std::chrono::steady_clock;
  Replay out;
  out.duration_s = run.duration_s();
  std::vector<bool> used(run.sensors.size(), false);
  for (std::size_t s = 0; s < run.sensors.size(); ++s) {
    used[s] = params.source(run.sensors[s].name) != nullptr;
    if (!used[s]) out.ignored_sensors.push_back(run.sensors[s].name);
  }
  Localizer loc(params, caster, ground);
  std::size_t io = 0, ii = 0, is = 0;
  const std::size_t total = run.odometry.size() + run.imu.size() + run.scans.size();
  std::size_t done = 0;
  double load_s = 0.0;
  PhaseTime last_predict, last_reseed;
  const auto t0 = Clock::now();
  const auto note = [&](const InputResult& r) {
    if (!r.accepted) {
      ++out.rejected;
      if (out.rejections.size() < 10) out.rejections.push_back(r.reason);
    }
  };
  while (io < run.odometry.size() || ii < run.imu.size() || is < run.scans.size()) {
    const double to = io < run.odometry.size() ? run.odometry[io].stamp_s : INFINITY;
    const double ti = ii < run.imu.size() ? run.imu[ii].stamp_s : INFINITY;
    const double ts = is < run.scans.size() ? run.scans[is].stamp_s : INFINITY;
    InputResult r;
    if (to <= ti && to <= ts) {
      r = loc.add_odometry(run.odometry[io++]);
    } else if (ti <= ts) {
      r = loc.add_inclination(run.imu[ii++]);
    } else {
      const ScanRecord& rec = run.scans[is];
      const SensorSpec& spec = run.sensors.at(rec.sensor);
      const std::size_t index = is++;
      ++done;
      if (!used[rec.sensor]) continue;
      const auto l0 = Clock::now();
      if (spec.type == SourceParams::Type::kLaser) {
        const Scan2D scan = scans.laser(index);
        load_s += std::chrono::duration<double>(Clock::now() - l0).count();
        r = loc.add_scan(scan, spec.base_to_sensor);
      } else {
        const PointCloud cloud = scans.cloud(index);
        load_s += std::chrono::duration<double>(Clock::now() - l0).count();
        r = loc.add_cloud(cloud, spec.base_to_sensor);
      }
      if (r.corrected) {
        // Cluster once for both.
        const std::vector<Mode> modes = loc.modes();
        const PoseEstimate e = loc.estimate(modes);
        out.steps.push_back({loc.stamp_s(), e.pose, e.quality, e.covariance.trace(),
                             loc.particles().size(), loc.last_correction_rays(),
                             1e3 * loc.timings().correct.last_s, spec.name, modes.size(),
                             e.return_quality, e.confident, loc.odometry_scale().scale(),
                             e.scan_match, loc.odometry_heading().turn_scale(),
                             loc.odometry_heading().drift_rad_per_m()});
        out.correct_ms.push_back(1e3 * loc.timings().correct.last_s);
      }
      if (r.reseeded) out.reseed_ms.push_back(1e3 * loc.timings().reseed.last_s);
      if (r.recovered) out.recoveries_s.push_back(loc.stamp_s());
      if (loc.timings().recover.count > out.recover_ms.size()) {
        out.recover_ms.push_back(1e3 * loc.timings().recover.last_s);
      }
      note(r);
      if (progress && done % 50 == 0)
        progress(static_cast<double>(io + ii + is) / static_cast<double>(total));
      continue;
    }
    if (r.predicted) out.predict_ms.push_back(1e3 * loc.timings().predict.last_s);
    note(r);
  }
  out.wall_s = std::chrono::duration<double>(Clock::now() - t0).count() - load_s;
  out.timings = loc.timings();
  out.recovery_searches = loc.recovery_searches();
  out.final_modes = loc.modes();
  out.odometry_scale = loc.odometry_scale().scale();
  out.turn_scale = loc.odometry_heading().turn_scale();
  out.heading_drift_rad_per_m = loc.odometry_heading().drift_rad_per_m();
  if (progress) progress(1.0);
  return out;
}

ErrorStats stats(std::vector<double> v) {
  ErrorStats s;
  if (v.empty()) return s;
  double sum = 0.0, sq = 0.0;
  for (const double x : v) {
    sum += x;
    sq += x * x;
  }
  const auto n = static_cast<double>(v.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sq / n);
  std::sort(v.begin(), v.end());
  s.max = v.back();
  s.p95 = v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * n)) - 1)];
  return s;
}

namespace {

/// Why a replay left no estimate to compare with the ground truth.
std::string why_unscored(const Replay& replay, const std::vector<StampedPose>& truth,
                         double settle_s) {
  std::ostringstream why;
  if (!replay.steps.empty()) {
    why << replay.steps.size() << " corrections, none within the ground truth (" << truth.size()
        << " poses) after the first " << settle_s << " s (--settle) of a run of "
        << replay.duration_s << " s";
  } else if (replay.ignored_sensors.empty()) {
    why << "the run made no correction (no scans)";
  } else {
    why << "no correction: the configuration names none of the run's sensors (";
    for (std::size_t i = 0; i < replay.ignored_sensors.size(); ++i)
      why << (i ? ", " : "") << replay.ignored_sensors[i];
    why << ")";
  }
  return why.str();
}

}  // namespace

Metrics score(const Replay& replay, const std::vector<StampedPose>& truth, double settle_s) {
  Metrics m;
  std::vector<double> t2, t3, yaw, roll, pitch, quality, cov;
  const double start = truth.empty() ? 0.0 : truth.front().stamp_s;
  for (const Step& s : replay.steps) {
    const std::optional<Pose3> gt = interpolate(truth, s.stamp_s);
    if (!gt || s.stamp_s < start + settle_s) continue;
    const Rpy e = s.pose.rpy();
    const Rpy g = gt->rpy();
    StepError err{s.stamp_s,
                  (s.pose.translation() - gt->translation()).head<2>().norm(),
                  (s.pose.translation() - gt->translation()).norm(),
                  std::abs(wrap_angle(e.yaw_rad - g.yaw_rad)),
                  std::abs(wrap_angle(e.roll_rad - g.roll_rad)),
                  std::abs(wrap_angle(e.pitch_rad - g.pitch_rad))};
    m.errors.push_back(err);
    t2.push_back(err.translation_2d_m);
    t3.push_back(err.translation_3d_m);
    yaw.push_back(err.yaw_rad);
    roll.push_back(err.roll_rad);
    pitch.push_back(err.pitch_rad);
    quality.push_back(s.quality);
    cov.push_back(s.covariance_trace);
  }
  m.samples = m.errors.size();
  if (m.samples == 0)
    throw std::runtime_error("nothing to score: " + why_unscored(replay, truth, settle_s));
  m.translation_2d = stats(t2);
  m.translation_3d = stats(t3);
  m.yaw = stats(yaw);
  m.roll = stats(roll);
  m.pitch = stats(pitch);
  m.quality_mean = stats(quality).mean;
  m.covariance_trace_mean = stats(cov).mean;
  m.correct_ms = stats(replay.correct_ms);
  m.predict_ms = stats(replay.predict_ms);
  m.reseed_ms = stats(replay.reseed_ms);
  m.realtime_factor = replay.wall_s > 0.0 ? replay.duration_s / replay.wall_s : 0.0;
  return m;
}

}  // namespace incline::eval

namespace incline::eval {

std::vector<KidnapOutcome> score_kidnaps(const Replay& replay,
                                         const std::vector<StampedPose>& truth,
                                         const std::vector<double>& stamps_s,
                                         const KidnapRules& rules) {
  const std::vector<Step>& steps = replay.steps;
  std::vector<KidnapOutcome> out;
  for (std::size_t k = 0; k < stamps_s.size(); ++k) {
    const double t = stamps_s[k];
    if (steps.empty() || !(t >= steps.front().stamp_s) || !(t < steps.back().stamp_s)) {
      throw std::invalid_argument("kidnap at " + std::to_string(t) +
                                  " s: outside the replay's corrections");
    }
    const double until =
        k + 1 < stamps_s.size() ? stamps_s[k + 1] : std::numeric_limits<double>::infinity();
    KidnapOutcome o;
    o.stamp_s = t;
    std::vector<double> before;
    for (const Step& s : steps) {
      if (s.stamp_s >= t - rules.trace_window_s && s.stamp_s < t)
        before.push_back(s.covariance_trace);
    }
    std::optional<double> trace_limit;
    if (!before.empty()) {
      std::nth_element(before.begin(), before.begin() + static_cast<long>(before.size() / 2),
                       before.end());
      trace_limit = rules.trace_factor * before[before.size() / 2];
    }
    bool first = true;
    // Start of the current stretch under recovered_m; NaN outside one.
    double good_since = std::numeric_limits<double>::quiet_NaN();
    for (const Step& s : steps) {
      // A step at the kidnap's stamp was made from scans taken before it.
      if (!(s.stamp_s > t) || s.stamp_s >= until) continue;
      const double dt = s.stamp_s - t;
      const std::optional<Pose3> gt = interpolate(truth, s.stamp_s);
      if (!gt) continue;
      const double error = (s.pose.translation() - gt->translation()).norm();
      if (first) o.error_after_m = error;
      first = false;
      if (!o.detect_quality_s && s.quality < rules.low_quality) o.detect_quality_s = dt;
      if (!o.detect_trace_s && trace_limit && s.covariance_trace > *trace_limit) {
        o.detect_trace_s = dt;
      }
      if (o.recovery_s) continue;
      if (error < rules.recovered_m) {
        if (std::isnan(good_since)) good_since = s.stamp_s;
        if (s.stamp_s - good_since >= rules.recovered_hold_s) o.recovery_s = good_since - t;
      } else {
        good_since = std::numeric_limits<double>::quiet_NaN();
      }
    }
    out.push_back(o);
  }
  return out;
}

namespace {

/// The fraction of the estimates within the truth's span that `claims`
/// while more than `off_m` off.
double wrong_while(const Replay& replay, const std::vector<StampedPose>& truth, double off_m,
                   const std::function<bool(const Step&)>& claims, const char* what) {
  std::size_t scored = 0;
  std::size_t wrong = 0;
  for (const Step& s : replay.steps) {
    const std::optional<Pose3> gt = interpolate(truth, s.stamp_s);
    if (!gt) continue;
    ++scored;
    if (claims(s) && (s.pose.translation() - gt->translation()).norm() > off_m) ++wrong;
  }
  if (scored == 0) {
    throw std::invalid_argument(std::string(what) + ": no estimate within the ground truth's span");
  }
  return static_cast<double>(wrong) / static_cast<double>(scored);
}

}  // namespace

double false_confidence(const Replay& replay, const std::vector<StampedPose>& truth, double off_m) {
  return wrong_while(
      replay, truth, off_m, [](const Step& s) { return s.confident; }, "false confidence");
}

double false_good_quality(const Replay& replay, const std::vector<StampedPose>& truth,
                          double good_quality, double off_m) {
  return wrong_while(
      replay, truth, off_m, [&](const Step& s) { return s.quality > good_quality; },
      "false good quality");
}

std::optional<double> converged_after(const Replay& replay, const std::vector<StampedPose>& truth,
                                      double max_m, double max_yaw_rad) {
  std::optional<double> since;  // the first step of the final run within bounds
  bool any = false;
  for (const Step& s : replay.steps) {
    const std::optional<Pose3> gt = interpolate(truth, s.stamp_s);
    if (!gt) continue;
    any = true;
    const bool within = (s.pose.translation() - gt->translation()).norm() < max_m &&
                        std::abs(wrap_angle(s.pose.yaw() - gt->yaw())) < max_yaw_rad;
    if (!within) {
      since.reset();
    } else if (!since) {
      since = s.stamp_s;
    }
  }
  if (!any) throw std::invalid_argument("convergence: no estimate within the ground truth's span");
  if (!since) return std::nullopt;
  return *since - truth.front().stamp_s;
}

}  // namespace incline::eval
