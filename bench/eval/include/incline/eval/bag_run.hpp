#pragma once
/// \file
/// A ROS 2 bag as a run: what `incline bag info` reports, the TF tree and
/// its time-interpolating buffer, and the conversion of a bag's scans,
/// clouds, odometry and IMU into a `Run` the replay reads (`incline localize
/// --bag`, `incline bag convert`).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "incline/core/localizer.hpp"
#include "incline/core/pose.hpp"
#include "incline/eval/rosbag.hpp"
#include "incline/eval/run.hpp"

namespace incline::eval::ros {

/// The transforms of /tf and /tf_static: one parent per frame, the dynamic
/// ones sampled in time and interpolated (translation linearly, rotation by
/// slerp), as tf2's buffer does.
class TransformBuffer {
 public:
  /// Adds parent -> child at `stamp_ns` (static: valid at every time).
  void add(const std::string& parent, const std::string& child, std::int64_t stamp_ns,
           const Pose3& parent_to_child, bool is_static);

  /// The pose of `frame` in `target` at `stamp_ns` (target -> frame), along
  /// the tree through their common ancestor; dynamic links are interpolated
  /// and held at their first or last sample up to `tolerance_ns` outside
  /// their span. Nothing when the frames are not connected or a link has no
  /// sample near enough.
  [[nodiscard]] std::optional<Pose3> lookup(const std::string& target, const std::string& frame,
                                            std::int64_t stamp_ns,
                                            std::int64_t tolerance_ns = 100'000'000) const;

  /// True when `frame` is `ancestor` or below it in the tree.
  [[nodiscard]] bool descends_from(const std::string& frame, const std::string& ancestor) const;

  struct Link {
    std::string parent;
    bool is_static{false};
    std::vector<std::int64_t> stamps_ns;  ///< ascending
    std::vector<Pose3> poses;             ///< parent -> child, one per stamp
  };
  /// Every frame that has a parent, by name.
  [[nodiscard]] const std::map<std::string, Link>& links() const { return links_; }
  /// Sorts the samples; call after the last add().
  void finish();

 private:
  [[nodiscard]] std::optional<Pose3> to_parent(const Link& link, std::int64_t stamp_ns,
                                               std::int64_t tolerance_ns) const;
  std::map<std::string, Link> links_;
};

/// Reads /tf and /tf_static (every tf2_msgs/msg/TFMessage topic; those named
/// *tf_static are static). Throws BagError naming the topic of a message
/// that does not decode.
TransformBuffer read_transforms(const Bag& bag);

/// What `incline bag info` reports.
struct BagSummary {
  std::vector<TopicInfo> topics;
  std::int64_t start_ns{0};  ///< first and last log time (0 when empty)
  std::int64_t end_ns{0};
  std::size_t messages{0};
  TransformBuffer tf;
  /// Topics whose type this reader does not decode (they are skipped).
  std::vector<std::string> unknown_types;
  [[nodiscard]] double duration_s() const { return 1e-9 * static_cast<double>(end_ns - start_ns); }
};

/// One pass over the bag. Throws BagError.
BagSummary summarize(const Bag& bag);

/// Which topics become which inputs of the run.
struct BagRunOptions {
  /// The robot's base (odometry's child frame); empty: the odometry
  /// message's child_frame_id, else base_footprint, else base_link.
  std::string base_frame;
  /// The odometry frame; empty: the odometry message's frame_id, else odom.
  std::string odom_frame;
  /// A nav_msgs/Odometry topic; empty: the bag's one such topic, else TF
  /// (odom_frame -> base_frame). "tf": TF even if there is a topic.
  std::string odom_topic;
  /// Correction sources: the run's sensor name -> the topic it reads.
  /// Empty: every LaserScan and PointCloud2 topic whose frame is on the
  /// robot, named after the topic (/scan -> scan).
  std::vector<std::pair<std::string, std::string>> sources;
  /// A sensor_msgs/Imu topic for roll and pitch; empty: the bag's one such
  /// topic, if one; "none": no IMU.
  std::string imu_topic;
};

/// `options` completed from a localizer config: its `base_frame` and
/// `odom_frame` where the options name none, and, when they list no
/// sources, one per configured source reading its `topic` (default /NAME).
BagRunOptions with_config(BagRunOptions options, const LocalizerParams& config);

/// A bag read as a run, its scans in memory.
struct BagRun {
  Run run;
  std::unique_ptr<ScanSource> scans;
  std::int64_t time_origin_ns{0};  ///< run time 0 (the first odometry stamp)
  std::string base_frame, odom_frame, odom_source;
  std::string imu_topic;                                     ///< empty: none
  std::vector<std::pair<std::string, std::string>> used;     ///< sensor -> topic
  std::vector<std::pair<std::string, std::string>> skipped;  ///< topic -> why
  std::size_t dropped_messages{0};  ///< scans that did not fit their sensor (counted, skipped)
};

/// Converts `bag`. Throws BagError naming the topic or frame for what cannot
/// make a run: no odometry, a named topic that is missing or of another
/// type, a sensor frame TF does not connect to the base, a message that does
/// not decode.
BagRun bag_to_run(const Bag& bag, const BagRunOptions& options = {});

/// `incline bag info --json`: {"bag", "storage", "files", "topics": [{"name",
/// "type", "count", "metadata_count" (null: none), "decoded"}], "messages",
/// "start_ns", "duration_s", "frames": [{"frame", "parent", "static",
/// "samples"}], "unknown_types"}.
nlohmann::json summary_json(const Bag& bag, const BagSummary& summary);

/// What a conversion used and skipped: {"base_frame", "odom_frame",
/// "odometry", "imu", "time_origin_ns", "sources": [{"sensor", "topic"}],
/// "skipped": [{"topic", "why"}], "dropped_messages", "scans"}.
nlohmann::json bag_run_json(const BagRun& run);

/// "/scan" -> "scan", "/velodyne/points" -> "velodyne_points".
std::string sensor_name_for(const std::string& topic);

}  // namespace incline::eval::ros
