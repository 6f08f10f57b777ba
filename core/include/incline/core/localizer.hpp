#pragma once
/// \file
/// The 6-DoF Monte Carlo localizer (paper Algorithm 1): prediction from
/// odometry, correction by batched ray casting, reseed, each at its own rate
/// and all driven by the inputs' timestamps.

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "incline/core/beam_model.hpp"
#include "incline/core/correction.hpp"
#include "incline/core/elevation_map.hpp"
#include "incline/core/estimate.hpp"
#include "incline/core/motion_model.hpp"
#include "incline/core/odometry_heading.hpp"
#include "incline/core/odometry_scale.hpp"
#include "incline/core/particles.hpp"
#include "incline/core/ray_caster.hpp"
#include "incline/core/recovery.hpp"
#include "incline/core/resampling.hpp"
#include "incline/core/sensor_data.hpp"
#include "incline/core/terrain.hpp"

namespace incline {

/// Everything the localizer is configured with. Names follow mh_amcl / Nav2
/// AMCL where the concept is the same; `mapping::load_localizer_params`
/// reads them from YAML (keys: localizer_keys.hpp). Each field: its unit and
/// where its default comes from; the reasons and measurements behind the
/// defaults are in bench/reports/parameter-defaults.md, by key.
struct LocalizerParams {
  /// How the filter starts (`init`).
  enum class Init {
    kPose,    ///< `pose`: around `init_pose`, spread by the init errors
    kGlobal,  ///< `global`: nowhere known; the first scans are searched for over the map
  };
  Init init{Init::kPose};
  Pose3 init_pose;                ///< `init_pose` {x, y, z, roll, pitch, yaw}; m, rad
  double init_error_x{0.1};       ///< std (m) of the initial x spread; upstream
  double init_error_y{0.1};       ///< std (m) of the initial y spread; upstream
  double init_error_yaw{0.05};    ///< std (rad) of the initial yaw spread; upstream
  std::size_t init_particles{0};  ///< drawn at a reset; 0 = initial_particles' rule; measured
  MotionParams motion;            ///< `translation_noise`, `rotation_noise`, ...
  /// `odom_calibration`, `odom_calibration_prior`
  OdometryScaleParams odom_calibration;
  /// `odom_heading_calibration`, `odom_heading_calibration_prior`
  OdometryHeadingParams odom_heading_calibration;
  TerrainParams terrain;              ///< `slope_half_baseline`, `planar`, `interpolate_ground`
  BeamModelParams beam_model;         ///< `likelihood_floor`, `hit_threshold_sigmas`, ...
  std::vector<SourceParams> sources;  ///< `correction_sources`
  ReseedParams reseed;                ///< `reseed_*`, `min_particles`, `max_particles`, ...
  RecoveryParams recovery;            ///< `recovery`, `recovery_*`
  double predict_rate_hz{100.0};      ///< Hz, predictions at most this often; paper
  double correct_rate_hz{10.0};  ///< Hz, corrections per source at most (scans between skip); paper
  double reseed_rate_hz{0.3};    ///< Hz, reseeds at least (earlier on low ESS); paper
  double max_input_age_s{0.5};   ///< s, inputs older than the odometry by more are rejected; choice
  /// m/s, `max_odometry_speed`: an odometry step faster than this is a
  /// glitch (rejected) or, when the next sample agrees with it, a reset of
  /// the odometry frame (the particles do not follow the jump); choice:
  /// above any ground robot
  double max_odometry_speed_mps{50.0};
  /// s, roll/pitch = mean of the inclination samples this recent (0 = the latest); measured
  double inclination_window_s{0.0};
  /// rad, step of the tilt search (README, "The localizer"; needs inclination; 0 = off); measured
  double tilt_search_step_rad{0.005};
  /// `min_scan_match`: a scan whose best particle matches fewer than this
  /// fraction of its returns (PoseEstimate::scan_match) leaves the weights
  /// as they were while another source matched its own within
  /// max_input_age (its quality still counts for the reseed and the
  /// recovery); for a sensor that sees what the map lacks (a person at the
  /// laser, a 2D laser grazing a hill). 0 = off; measured: at 0.4 no net
  /// gain on the paper world (2D + 3D: the largest max fell on 4 seeds and
  /// rose on 2 others; bench/reports/2026-12-17-defaults/, "Scans no
  /// particle explains")
  double min_scan_match{0.0};
  /// rad, `slope_sigma`: the inclination weighs each particle by how well
  /// the map's ground slope under it (terrain.hpp, attitude_from_map)
  /// explains the measured roll and pitch, a Gaussian of this std capped at
  /// 3 std (an edge or a step in the map says nothing); once per correction
  /// cycle. Where the terrain's slope varies (hills, ramp ends) it places the
  /// robot when the scans see only ground (README, "The localizer"; needs
  /// inclination; 0 = off); measured
  double slope_sigma_rad{0.0};
  std::string backend{"terrain"};  ///< ray caster by name, for whoever builds it; measured
  /// Frames of a ROS 2 bag's TF tree (`incline localize --bag`): the robot's
  /// base (empty: the odometry's child frame) and odometry frame (empty: the
  /// odometry's frame_id); ROS convention
  std::string base_frame;
  std::string odom_frame;
  int threads{0};         ///< caster threads, 0 = all cores
  std::uint64_t seed{1};  ///< of every random stream
  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
  /// The source named `name`, or nullptr.
  [[nodiscard]] const SourceParams* source(const std::string& name) const;
};

/// How many particles a reset around a pose draws: `init_particles`, or
/// where that is 0 one per cell of the initial spread's +-1 sigma box, at
/// least (min + max) / 2 and at most 4000. A cell, 5 cm x 5 cm x 0.02 rad,
/// is about the width of a correction's likelihood peak. The second
/// correction's reseed brings the count within [min, max]. A 0.3 m / 0.1
/// rad spread draws 1440: with the 130 of (min + max) / 2 none may land
/// near the truth, and the filter settles on the best of the poor ones
/// (from a steep hill's side, 0.41 m off at 5 s with a 3D lidar, 0.42 m
/// with the laser and the 294 of cells widened for its fewer readings);
/// bench/reports/2026-12-17-defaults/, "The first draw".
[[nodiscard]] std::size_t initial_particles(const LocalizerParams& params);

/// What the localizer did with one input.
struct InputResult {
  bool accepted{true};
  std::string reason;  ///< why it was rejected, or why a scan was skipped
  bool predicted{false};
  bool corrected{false};
  bool reseeded{false};
  bool recovered{false};  ///< a recovery search replaced the particles (recovery.hpp)
};

/// Wall time spent in one phase.
struct PhaseTime {
  std::size_t count{0};
  double total_s{0.0};
  double last_s{0.0};
  [[nodiscard]] double mean_ms() const {
    return count == 0 ? 0.0 : 1e3 * total_s / static_cast<double>(count);
  }
};

/// Time spent in each phase since construction or `reset`.
struct PhaseTimes {
  PhaseTime predict, correct, reseed, recover;
};

/// The filter. Not thread-safe: feed it from one thread (the caster spreads
/// each correction over its own threads).
class Localizer {
 public:
  /// Keeps references to `caster` and `ground`, which must outlive it.
  /// Throws std::invalid_argument for invalid parameters.
  Localizer(LocalizerParams params, const RayCaster& caster, const ElevationMap& ground);

  /// Starts over around `pose` with the configured init errors,
  /// initial_particles(params) of them.
  void reset(const Pose3& pose);
  /// Starts over knowing nothing (global localization): the particles are
  /// spread over the map's ground until every source has a scan (or 0.5 s
  /// of scans), which are then searched for over the whole map, coarse to
  /// fine (recovery.hpp, `global_*`). Throws std::invalid_argument when the
  /// map has no traversable ground or no extent.
  void reset_global();

  /// Odometry (odom -> base_footprint). Predicts when a prediction period
  /// has passed since the last one. Rejects non-finite and out-of-order input.
  InputResult add_odometry(const Odometry& odometry);
  /// Roll and pitch of the base; used instead of the slope while recent.
  InputResult add_inclination(const Inclination& inclination);
  /// A 2D scan of a `laser` source, its extrinsic base -> sensor at its time.
  /// Throws std::invalid_argument for a sensor that is not configured, or
  /// configured as a point cloud.
  InputResult add_scan(const Scan2D& scan, const Pose3& base_to_sensor);
  /// A point set of a `pointcloud` source.
  InputResult add_cloud(const PointCloud& cloud, const Pose3& base_to_sensor);

  /// The reported mode's weighted mean pose and covariance (its particles
  /// alone: a second hypothesis does not pull the answer between the two),
  /// with the last correction's quality (Eq. 9 over every particle). The
  /// reported mode is the heaviest, except while a recovery search's
  /// newcomer competes with the mode reported when it came: that mode stays
  /// reported (found again where the odometry has moved it) while it weighs
  /// at least a tenth of the heaviest and until it holds 90 % again. A
  /// newcomer found on scans of a few readings does not make the answer hop
  /// to it and back; after a kidnap the old mode's weight falls by far more
  /// than ten at the first correction.
  [[nodiscard]] PoseEstimate estimate() const;
  /// The same from `all` = modes(), for a caller that wants both.
  [[nodiscard]] PoseEstimate estimate(const std::vector<Mode>& all) const;
  /// Every mode (cluster of particles within 0.5 m and 0.35 rad of its
  /// heaviest), heaviest first, each with its weight, pose, covariance and
  /// quality: the hypotheses the filter keeps.
  [[nodiscard]] std::vector<Mode> modes() const;
  [[nodiscard]] const ParticleSet& particles() const { return particles_; }
  [[nodiscard]] const PhaseTimes& timings() const { return times_; }
  [[nodiscard]] const LocalizerParams& params() const { return params_; }
  /// Stamp of the state the particles are in (latest odometry used), s.
  [[nodiscard]] double stamp_s() const { return stamp_s_; }
  /// Eq. (9) of the last correction (what estimate() reports as quality).
  [[nodiscard]] double quality() const { return quality_; }
  /// Rays cast by the last correction.
  [[nodiscard]] std::size_t last_correction_rays() const { return last_rays_; }
  /// Recoveries since construction or `reset`: searches whose answer
  /// replaced the particles (a global search counts).
  [[nodiscard]] std::size_t recoveries() const { return recoveries_; }
  /// Searches since construction or `reset`, whether or not they replaced
  /// the particles.
  [[nodiscard]] std::size_t recovery_searches() const { return searches_; }
  /// The odometry's distance scale as calibrated so far (odometry_scale.hpp,
  /// `odom_calibration`; 1 when off). A reset keeps it: it is the wheels'.
  [[nodiscard]] const OdometryScale& odometry_scale() const { return odom_scale_; }
  /// The odometry's turn scale and heading drift as calibrated so far
  /// (odometry_heading.hpp, `odom_heading_calibration`); kept by a reset.
  [[nodiscard]] const OdometryHeading& odometry_heading() const { return odom_heading_; }

 private:
  /// reset() with `count` particles.
  void start_around(const Pose3& pose, std::size_t count);
  void predict_to_latest();
  InputResult correct(SourceBatch batch, double stamp_s, std::size_t source_index);
  /// The tilt search (LocalizerParams::tilt_search_step_rad): scores every 4th
  /// reading of `batch` at the weighted mean pose with roll and pitch = the
  /// inclination plus -2..2 steps each (25 poses, Gaussian prior of 2 steps),
  /// sets `tilt_offset_` to the best and re-settles the particles on it.
  void search_tilt(const SourceBatch& batch);
  /// Recovery (recovery.hpp): after a correction of source `source_index`,
  /// counts how long the quality has been low and searches when it is long
  /// enough.
  /// A scan of fewer than `recovery_min_readings` `readings` is skipped.
  bool maybe_recover(std::size_t source_index, double stamp_s, std::size_t readings);
  /// s, how long after the last attempt the next may start: `recovery_after`
  /// while the attempts widen, then doubling with each further one to 16x.
  [[nodiscard]] double recovery_gap_s() const;
  /// One attempt: lattice candidates around the best particle within the
  /// attempt's radius, scored on the sources' latest scans, thinned; the
  /// best 64 are refined by 16 jittered copies each. A `hard` attempt (the
  /// quality under its threshold) past `recovery_max_radius` searches the
  /// whole map instead; a soft one (a drop against the reference) uses a
  /// quarter of the poses and readings and refines the best 16. The found
  /// poses and the current particles are then scored together on the held
  /// readings the search did not use; the best of them (as many as there
  /// were particles, or max_particles after a global search) join the set
  /// as a second hypothesis at a third of the weight only when the best
  /// lies away from the current best, fits 0.7 times the episode's
  /// reference quality and outscores every pose near the current best by
  /// `recovery_margin` + ln(poses tried) (soft: 10 nats at least). Returns
  /// whether they joined, or nothing (and searches nothing) when the held
  /// readings that would judge them are fewer than `recovery_min_readings`.
  std::optional<bool> recover(double stamp_s, bool hard);
  /// The global search (recovery.hpp, `global_*`): the lattice over the
  /// map's ground on a coarse scan, one round of refinement, then each of
  /// the best distinct places refined to its own best fit
  /// (refine_places); the best `max_particles` become the set.
  void search_globally(double stamp_s);
  /// That search's last pool, weighted; `candidates`: its lattice's size.
  ParticleSet global_search(double stamp_s, std::size_t& candidates);
  /// The sources' held scans no older than max_input_age, thinned to about
  /// `readings` each (every other reading at most), seen from where the
  /// particles are now; `other_half`: the readings between those (the held
  /// scans keep twice as many), none of them shared.
  [[nodiscard]] std::vector<SourceBatch> held_scans(double stamp_s, std::size_t readings,
                                                    bool other_half = false) const;
  /// One round of a search: the best `keep` and `copies` jittered copies of each.
  struct SearchRound {
    std::size_t keep;
    std::size_t copies;
  };
  /// Scores `pool` on `coarse`; then per round keeps the best, adds their
  /// copies (spread half a lattice step, halved each round) and scores all
  /// on `fine`. Returns the last pool, weighted.
  ParticleSet search(ParticleSet pool, const std::vector<SourceBatch>& coarse,
                     const std::vector<SourceBatch>& fine, const Lattice& lattice,
                     std::span<const SearchRound> rounds, Rng& rng);
  /// The distinct places of `pool` (its modes), the best 16 by their best
  /// pose, each refined on its own, one round per entry of `rounds` (the
  /// scans that round scores on): its best 8 poses and 8 jittered copies of
  /// each, the spread from `spread` of a lattice step, halved each round;
  /// all places scored together. Two places the scans cannot tell apart
  /// then score alike: a place whose lattice poses happened to land
  /// further from its best fit is not dropped for that. Returns the last
  /// round's pool, weighted.
  ParticleSet refine_places(const ParticleSet& pool,
                            std::span<const std::vector<SourceBatch>> rounds,
                            const Lattice& lattice, double spread, Rng& rng);
  /// Appends `parent` and `copies` copies of it jittered by `spread`
  /// lattice steps (x, y) and heading steps (yaw), settled on the ground
  /// (none off traversable ground), all with odometry scale `scale`, to
  /// `next`. Returns the parent's index there.
  std::size_t spawn(ParticleSet& next, const Pose3& parent, double scale, std::size_t copies,
                    double spread, const Lattice& lattice, Rng& rng) const;
  /// The set becomes the best `count` of `pool`, with their weights.
  void adopt_best(const ParticleSet& pool, std::size_t count);
  /// The reseed (resampling.hpp) into about `count` particles, mode by mode
  /// (each of weight >= 0.1 %, at most 8, a share of the count as of its
  /// weight but a tenth at least) so that a second hypothesis is not lost
  /// to the first's few best particles.
  void renew_by_mode(std::size_t count, std::uint64_t event);
  void settle(Pose3& pose) const;
  /// The roll and pitch settle() gives the particles (the inclination plus
  /// the tilt offset), when the inclination is fresh.
  [[nodiscard]] std::optional<Rpy> measured_attitude() const;
  /// LocalizerParams::slope_sigma_rad: multiplies the weights by the slope
  /// likelihood, at most once per 1 / correct_rate.
  void weigh_by_slope(double stamp_s);
  /// The index in `all` (heaviest first) of the mode estimate() reports,
  /// when that is not the heaviest (see estimate()).
  [[nodiscard]] std::optional<std::size_t> incumbent_mode(const std::vector<Mode>& all) const;
  /// After a correction: follows the incumbent, or ends its hold.
  void hold_estimate();
  /// After a correction: the step since the previous confident estimate
  /// goes into the odometry's scale (`recovered`: the estimate jumped, the
  /// step is not travel).
  void calibrate_odometry(bool recovered);
  /// Whether a source other than `source_index` matched its last scan
  /// (min_scan_match) within max_input_age of `stamp_s`.
  [[nodiscard]] bool another_source_matches(std::size_t source_index, double stamp_s) const;
  [[nodiscard]] std::optional<Pose3> odometry_at(double stamp_s) const;
  const SourceParams& checked_source(const std::string& name, SourceParams::Type type) const;

  LocalizerParams params_;
  const RayCaster& caster_;
  const ElevationMap& ground_;
  Corrector corrector_;
  ParticleSet particles_;
  PhaseTimes times_;
  double quality_{0.0};
  double return_quality_{0.0};  // of the last correction (CorrectionStats)
  double scan_match_{0.0};      // of the last correction (CorrectionStats::best_return_fraction)
  std::vector<double> held_weights_;  // before a correction that min_scan_match may undo
  std::size_t returns_{0};
  std::size_t last_rays_{0};

  std::deque<Odometry> odometry_;        // recent odometry, oldest first
  std::optional<Odometry> jumped_;       // the latest sample rejected as a jump
  std::optional<Pose3> predicted_odom_;  // odometry pose the particles are at
  OdometryScale odom_scale_;
  OdometryHeading odom_heading_;
  // The last confident estimate and the odometry pose then (calibrate_odometry).
  std::optional<std::pair<Pose3, Pose3>> calibrated_at_;
  double predicted_stamp_s_{0.0};
  double stamp_s_{0.0};
  std::optional<Inclination> inclination_;                // the window's mean, newest stamp
  std::deque<Inclination> inclinations_;                  // the samples in the window
  Eigen::Vector2d tilt_offset_{Eigen::Vector2d::Zero()};  // found for inclination_
  std::vector<double> last_correct_s_;                    // per source, NaN = never
  // Per source, the stamp of its last correction that min_scan_match let
  // through on its own (NaN: none, or the last did not match).
  std::vector<double> matched_s_;
  std::vector<double> last_scan_s_;  // per source, NaN = none yet
  std::optional<double> last_reseed_s_;
  bool wide_draw_{false};  // a reset drew more than max_particles: the next reseed trims
  std::optional<double> last_slope_s_;  // when weigh_by_slope last weighed
  std::uint64_t predict_events_{0};
  std::uint64_t reseed_events_{0};
  static constexpr double kNever = -1e300;
  /// A source's latest scan, thinned for the recovery, and the odometry
  /// pose the particles were at when it corrected them.
  struct HeldScan {
    SourceBatch batch;
    Pose3 odom;
    double stamp_s{kNever};
  };
  std::vector<HeldScan> held_;        // per source
  std::vector<double> quality_ref_;   // per source, the slow reference average; NaN = none yet
  std::vector<double> quality_fast_;  // per source, the fast average; NaN = none yet
  std::vector<double> low_since_;     // per source, first of its run of low corrections; NaN = none
  std::optional<double> last_recovery_s_;  // of the latest attempt
  int recovery_attempts_{0};               // since quality was last good: the radius doubles
  double episode_reference_{0.0};          // mean reference quality at the episode's first search
  std::uint64_t recovery_events_{0};
  std::size_t recoveries_{0};
  std::size_t searches_{0};
  // While a recovery's newcomer competes: the mode reported when it came,
  // its pose after the last correction and the odometry pose then.
  std::optional<std::pair<Pose3, Pose3>> incumbent_;
  static constexpr double kModeRadius_m = 0.5, kModeYaw_rad = 0.35, kSwitchOdds = 10.0,
                          kConfidentWeight = 0.9;
  bool global_pending_{false};           // reset_global: the search waits for scans
  std::optional<double> pending_since_;  // stamp of the first scan it waited with
};

}  // namespace incline
