#pragma once
/// \file
/// The correction step (paper Eq. 5-7, Algorithm 1): every used reading of
/// every source from every particle, cast in one batch per source, scored,
/// and multiplied into the particles' weights.

#include <cstdint>
#include <span>
#include <vector>

#include "incline/core/beam_model.hpp"
#include "incline/core/particles.hpp"
#include "incline/core/ray_caster.hpp"

namespace incline {

/// The readings of one source for one correction.
struct SourceBatch {
  const SourceParams* source{nullptr};
  Readings readings;
  Pose3 base_to_sensor;  ///< extrinsic at the scan's time
  float max_range_m{10.0F};
};

/// What one correction did.
struct CorrectionStats {
  std::size_t rays{0};  ///< particles x readings over all sources
  double quality{0.0};  ///< Eq. (9) for this correction
  /// Readings with a return (a finite range), over all sources: a "no
  /// return" that the map agrees with counts as a hit in Eq. (9), and in
  /// the open every place agrees with it.
  std::size_t returns{0};
  /// Eq. (9) over those readings alone: the mean over particles of the
  /// returns that matched / returns; 0 when there are none.
  double return_quality{0.0};
  /// The largest, over particles, of the returns that matched / returns:
  /// how well the best place among the particles explains the scan; 0 when
  /// there are no returns.
  double best_return_fraction{0.0};
};

/// Runs corrections; keeps the per-reading scratch between calls so that a
/// full 3D-lidar correction allocates nothing after the first.
class Corrector {
 public:
  explicit Corrector(const BeamModelParams& params = {}) : model_(params) {}

  /// Weights: w_i <- w_i * prod_sources exp(scale_s * sum_readings log p),
  /// in log space, then normalised; hits and possible hits are reset and
  /// counted over all sources; quality = mean over particles of hits /
  /// possible_hits (Eq. 9). Deterministic for any number of caster threads:
  /// each reading's score is stored, then summed per particle in order.
  CorrectionStats correct(ParticleSet& particles, std::span<const SourceBatch> batches,
                          const RayCaster& caster);

  [[nodiscard]] const BeamLikelihood& model() const { return model_; }

 private:
  BeamLikelihood model_;
  std::vector<float> log_p_;
  std::vector<std::uint8_t> hit_;
  std::vector<std::uint8_t> returned_;  // per reading of a batch: 1 = a finite range
  std::vector<SensorFrame> frames_;
  std::vector<double> log_weight_;
  std::vector<std::size_t> return_hits_;  // per particle, over the sources
};

/// Eq. (9): the mean over particles (with possible hits) of hits /
/// possible_hits; 0 when no particle has any.
double quality(const ParticleSet& particles);

}  // namespace incline
