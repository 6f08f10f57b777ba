#include "incline/core/correction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace incline {

double quality(const ParticleSet& particles) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    if (particles.possible_hits[i] > 0.0F) {
      sum += static_cast<double>(particles.hits[i] / particles.possible_hits[i]);
      ++n;
    }
  }
  return n == 0 ? 0.0 : sum / static_cast<double>(n);
}

CorrectionStats Corrector::correct(ParticleSet& particles, std::span<const SourceBatch> batches,
                                   const RayCaster& caster) {
  const std::size_t n = particles.size();
  CorrectionStats stats;
  std::fill(particles.hits.begin(), particles.hits.end(), 0.0F);
  std::fill(particles.possible_hits.begin(), particles.possible_hits.end(), 0.0F);
  log_weight_.resize(n);
  for (std::size_t i = 0; i < n; ++i) log_weight_[i] = std::log(particles.weights[i]);
  return_hits_.assign(n, 0);  // per particle, over the sources

  for (const SourceBatch& batch : batches) {
    const std::size_t beams = batch.readings.ranges_m.size();
    if (beams == 0 || n == 0) continue;
    frames_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Pose3 sensor = particles.poses[i] * batch.base_to_sensor;
      frames_[i].rotation = sensor.rotation().toRotationMatrix().cast<float>();
      frames_[i].position = sensor.translation().cast<float>();
    }
    log_p_.resize(n * beams);
    hit_.resize(n * beams);
    const auto inv_sigma = static_cast<float>(1.0 / batch.source->distance_perception_error);
    const std::span<const float> measured(batch.readings.ranges_m);
    returned_.resize(beams);
    for (std::size_t b = 0; b < beams; ++b) {
      returned_[b] = std::isfinite(measured[b]) ? 1 : 0;
      stats.returns += returned_[b];
    }
    caster.cast_beams(frames_, batch.readings.directions, batch.max_range_m,
                      [&](std::size_t f, std::size_t first, std::span<const RayResult> results) {
                        float* lp = log_p_.data() + f * beams + first;
                        std::uint8_t* h = hit_.data() + f * beams + first;
                        for (std::size_t b = 0; b < results.size(); ++b) {
                          const BeamLikelihood::Score s =
                              model_.score(measured[first + b], results[b], inv_sigma);
                          lp[b] = s.log_p;
                          h[b] = s.hit ? 1 : 0;
                        }
                      });
    const double effective = batch.source->effective_readings;
    const double scale =
        effective > 0.0 ? std::min(1.0, effective / static_cast<double>(beams)) : 1.0;
    for (std::size_t i = 0; i < n; ++i) {
      const float* lp = log_p_.data() + i * beams;
      const std::uint8_t* h = hit_.data() + i * beams;
      double sum = 0.0;
      unsigned hits = 0;
      unsigned return_hits = 0;
      for (std::size_t b = 0; b < beams; ++b) {
        sum += static_cast<double>(lp[b]);
        hits += h[b];
        return_hits += h[b] & returned_[b];
      }
      log_weight_[i] += scale * sum;
      particles.hits[i] += static_cast<float>(hits);
      return_hits_[i] += return_hits;
      particles.possible_hits[i] += static_cast<float>(beams);
    }
    stats.rays += n * beams;
  }
  particles.set_log_weights(log_weight_);  // every weight underflowed: uniform
  stats.quality = quality(particles);
  if (stats.returns > 0 && n > 0) {  // every particle scored the same returns
    const std::size_t return_hits_all =
        std::accumulate(return_hits_.begin(), return_hits_.end(), std::size_t{0});
    stats.return_quality = static_cast<double>(return_hits_all) /
                           (static_cast<double>(n) * static_cast<double>(stats.returns));
    stats.best_return_fraction =
        static_cast<double>(*std::max_element(return_hits_.begin(), return_hits_.end())) /
        static_cast<double>(stats.returns);
  }
  return stats;
}

}  // namespace incline
