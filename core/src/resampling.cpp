#include "incline/core/resampling.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "incline/core/random.hpp"

namespace incline {
namespace {

/// Stream index of particle `i` in renewal `event`: distinct from every other
/// renewal's and from the other phases' streams.
std::uint64_t stream(std::uint64_t event, std::size_t i) {
  return (0x2ULL << 60U) ^ (event << 24U) ^ static_cast<std::uint64_t>(i);
}

Pose3 jittered(const Pose3& pose, const ReseedParams& params, Rng& rng) {
  const Rpy rpy = pose.rpy();
  return Pose3::from_xyz_rpy(pose.x() + params.noise_xy_m * rng.normal(),
                             pose.y() + params.noise_xy_m * rng.normal(), pose.z(), rpy.roll_rad,
                             rpy.pitch_rad, rpy.yaw_rad + params.noise_yaw_rad * rng.normal());
}

/// Particle `i`'s odometry scale (1 for sets built without scales).
double scale_of(const ParticleSet& p, std::size_t i) {
  return i < p.odom_scales.size() ? p.odom_scales[i] : 1.0;
}

void reseed(const ParticleSet& in, ParticleSet& out, std::size_t count, const ReseedParams& params,
            std::uint64_t seed, std::uint64_t event) {
  const std::vector<std::size_t> order = heaviest_first(in);
  const auto frac = [&](double f) {
    return static_cast<std::size_t>(std::floor(static_cast<double>(count) * f));
  };
  const std::size_t losers = std::clamp<std::size_t>(frac(params.percentage_losers), 1, count);
  const std::size_t kept = std::min(count - losers, in.size());
  const std::size_t winners =
      std::clamp<std::size_t>(frac(params.percentage_winners), 1, in.size());
  for (std::size_t i = 0; i < kept; ++i) {
    out.poses.push_back(in.poses[order[i]]);
    out.odom_scales.push_back(scale_of(in, order[i]));
  }
  const double index_std = static_cast<double>(winners) / 2.0;
  for (std::size_t i = out.size(); i < count; ++i) {
    Rng rng(seed, stream(event, i));
    // Half-normal index over the winners (paper, section "Reseed").
    const auto k =
        std::min(winners - 1, static_cast<std::size_t>(std::abs(rng.normal()) * index_std));
    out.poses.push_back(jittered(in.poses[order[k]], params, rng));
    out.odom_scales.push_back(scale_of(in, order[k]));
  }
}

void low_variance(const ParticleSet& in, ParticleSet& out, std::size_t count,
                  const ReseedParams& params, std::uint64_t seed, std::uint64_t event) {
  Rng start(seed, stream(event, count));
  const double step = 1.0 / static_cast<double>(count);
  double target = start.uniform() * step;
  double cumulative = in.weights[0];
  std::size_t src = 0;
  std::size_t last_src = in.size();  // none yet
  for (std::size_t i = 0; i < count; ++i) {
    while (target > cumulative && src + 1 < in.size()) cumulative += in.weights[++src];
    if (src == last_src) {
      Rng rng(seed, stream(event, i));
      out.poses.push_back(jittered(in.poses[src], params, rng));
    } else {
      out.poses.push_back(in.poses[src]);
    }
    out.odom_scales.push_back(scale_of(in, src));
    last_src = src;
    target += step;
  }
}

}  // namespace

std::vector<std::size_t> heaviest_first(const ParticleSet& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return p.weights[a] > p.weights[b]; });
  return order;
}

std::size_t adapted_count(std::size_t count, double quality, const ReseedParams& params) {
  std::size_t next = count;
  if (quality < params.low_quality_threshold) {
    next = count + params.particles_step;
  } else if (quality > params.good_quality_threshold) {
    next = count > params.particles_step ? count - params.particles_step : 0;
  }
  return std::clamp(next, params.min_particles, params.max_particles);
}

void renew(ParticleSet& particles, std::size_t count, const ReseedParams& params,
           std::uint64_t seed, std::uint64_t event) {
  if (particles.size() == 0 || count == 0) return;
  ParticleSet next;
  next.poses.reserve(count);
  next.odom_scales.reserve(count);
  if (params.method == ReseedParams::Method::kReseed) {
    reseed(particles, next, count, params, seed, event);
  } else {
    low_variance(particles, next, count, params, seed, event);
  }
  next.resize(count);
  next.set_uniform_weights();
  particles = std::move(next);
}

}  // namespace incline
