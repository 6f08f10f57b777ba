#include "incline/eval/bag_run.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <variant>

#include "incline/eval/cdr.hpp"

namespace incline::eval::ros {
namespace {

constexpr const char* kLaserScan = "sensor_msgs/msg/LaserScan";
constexpr const char* kPointCloud2 = "sensor_msgs/msg/PointCloud2";
constexpr const char* kOdometry = "nav_msgs/msg/Odometry";
constexpr const char* kTf = "tf2_msgs/msg/TFMessage";
constexpr const char* kImu = "sensor_msgs/msg/Imu";

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// Runs `decode`, turning its CdrError into a BagError naming the topic and
/// the message's place.
template <typename F>
auto decoded(const Bag& bag, const BagMessage& m, std::size_t index, F&& decode) {
  try {
    return decode(m.data);
  } catch (const CdrError& e) {
    throw BagError(bag.path(), "topic " + bag.topics()[m.topic].name + ", message " +
                                   std::to_string(index) + ": " + e.what());
  }
}

std::vector<bool> only(const Bag& bag, const std::set<std::size_t>& topics) {
  std::vector<bool> wanted(bag.topics().size(), false);
  for (const std::size_t t : topics) wanted[t] = true;
  return wanted;
}

/// The scans of a converted bag, held in memory by record index.
class MemoryScans final : public ScanSource {
 public:
  std::vector<std::variant<Scan2D, PointCloud>> data;
  [[nodiscard]] Scan2D laser(std::size_t index) const override {
    return std::get<Scan2D>(data.at(index));
  }
  [[nodiscard]] PointCloud cloud(std::size_t index) const override {
    return std::get<PointCloud>(data.at(index));
  }
};

}  // namespace

// ---- TransformBuffer -------------------------------------------------------

void TransformBuffer::add(const std::string& parent, const std::string& child,
                          std::int64_t stamp_ns, const Pose3& parent_to_child, bool is_static) {
  Link& link = links_[child];
  if (link.stamps_ns.empty()) {
    link.parent = parent;
    link.is_static = is_static;
  }
  // A frame re-parented, or static and dynamic at once: the first word wins
  // (tf2 warns and does the same).
  if (link.parent != parent) return;
  if (is_static) {
    link.is_static = true;
    link.stamps_ns.assign(1, stamp_ns);
    link.poses.assign(1, parent_to_child);
    return;
  }
  if (link.is_static) return;
  link.stamps_ns.push_back(stamp_ns);
  link.poses.push_back(parent_to_child);
}

void TransformBuffer::finish() {
  for (auto& [child, link] : links_) {
    if (std::is_sorted(link.stamps_ns.begin(), link.stamps_ns.end())) continue;
    std::vector<std::size_t> order(link.stamps_ns.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return link.stamps_ns[a] < link.stamps_ns[b];
    });
    Link sorted;
    sorted.parent = link.parent;
    sorted.is_static = link.is_static;
    for (const std::size_t i : order) {
      sorted.stamps_ns.push_back(link.stamps_ns[i]);
      sorted.poses.push_back(link.poses[i]);
    }
    link = std::move(sorted);
  }
}

std::optional<Pose3> TransformBuffer::to_parent(const Link& link, std::int64_t stamp_ns,
                                                std::int64_t tolerance_ns) const {
  if (link.poses.empty()) return std::nullopt;
  if (link.is_static) return link.poses.front();
  const auto& s = link.stamps_ns;
  if (stamp_ns <= s.front()) {
    if (s.front() - stamp_ns > tolerance_ns) return std::nullopt;
    return link.poses.front();
  }
  if (stamp_ns >= s.back()) {
    if (stamp_ns - s.back() > tolerance_ns) return std::nullopt;
    return link.poses.back();
  }
  const auto hi =
      static_cast<std::size_t>(std::upper_bound(s.begin(), s.end(), stamp_ns) - s.begin());
  const std::size_t lo = hi - 1;
  const double span = static_cast<double>(s[hi] - s[lo]);
  const double a = span > 0 ? static_cast<double>(stamp_ns - s[lo]) / span : 0.0;
  return link.poses[lo].interpolate(link.poses[hi], a);
}

std::optional<Pose3> TransformBuffer::lookup(const std::string& target, const std::string& frame,
                                             std::int64_t stamp_ns,
                                             std::int64_t tolerance_ns) const {
  // The chain from each frame up towards the root, as far as the links
  // have samples near the time: (ancestor, pose of the start in it).
  const auto chain = [&](const std::string& start) {
    std::vector<std::pair<std::string, Pose3>> up{{start, Pose3()}};
    std::set<std::string> seen{start};
    std::string f = start;
    Pose3 acc;
    for (auto it = links_.find(f); it != links_.end(); it = links_.find(f)) {
      const std::optional<Pose3> p = to_parent(it->second, stamp_ns, tolerance_ns);
      if (!p) break;  // no sample near: the chain ends here
      acc = *p * acc;
      f = it->second.parent;
      if (!seen.insert(f).second) break;  // a loop: stop where it closes
      up.emplace_back(f, acc);
    }
    return up;
  };
  const auto a = chain(frame);
  const auto b = chain(target);
  for (const auto& [fa, pa] : a) {
    for (const auto& [fb, pb] : b) {
      // Common ancestor: pa = pose of frame in it, pb = pose of target in it.
      if (fa == fb) return pb.inverse() * pa;
    }
  }
  return std::nullopt;
}

bool TransformBuffer::descends_from(const std::string& frame, const std::string& ancestor) const {
  std::string f = frame;
  for (std::size_t hops = 0; hops <= links_.size(); ++hops) {
    if (f == ancestor) return true;
    const auto it = links_.find(f);
    if (it == links_.end()) return false;
    f = it->second.parent;
  }
  return false;
}

TransformBuffer read_transforms(const Bag& bag) {
  TransformBuffer tf;
  std::set<std::size_t> topics;
  for (std::size_t i = 0; i < bag.topics().size(); ++i) {
    if (bag.topics()[i].type == kTf) topics.insert(i);
  }
  std::vector<std::size_t> counts(bag.topics().size(), 0);
  bag.read(
      [&](const BagMessage& m) {
        const bool is_static = ends_with(bag.topics()[m.topic].name, "tf_static");
        for (const TransformMsg& t : decoded(bag, m, counts[m.topic]++, decode_tf_message)) {
          tf.add(t.header.frame_id, t.child_frame_id, t.header.stamp_ns, t.transform, is_static);
        }
      },
      only(bag, topics));
  tf.finish();
  return tf;
}

BagSummary summarize(const Bag& bag) {
  BagSummary s;
  s.topics = bag.topics();
  bool first = true;
  bag.read([&](const BagMessage& m) {
    if (first || m.log_time_ns < s.start_ns) s.start_ns = m.log_time_ns;
    if (first || m.log_time_ns > s.end_ns) s.end_ns = m.log_time_ns;
    first = false;
    ++s.messages;
  });
  s.tf = read_transforms(bag);
  for (const TopicInfo& t : bag.topics()) {
    if (!is_known_type(t.type)) s.unknown_types.push_back(t.name + " (" + t.type + ")");
  }
  return s;
}

std::string sensor_name_for(const std::string& topic) {
  std::string name;
  for (const char c : topic) {
    if (c == '/') {
      if (!name.empty()) name += '_';
    } else {
      name += c;
    }
  }
  while (!name.empty() && name.back() == '_') name.pop_back();
  return name.empty() ? "sensor" : name;
}

// ---- bag -> run ------------------------------------------------------------

BagRunOptions with_config(BagRunOptions o, const LocalizerParams& p) {
  if (o.base_frame.empty()) o.base_frame = p.base_frame;
  if (o.odom_frame.empty()) o.odom_frame = p.odom_frame;
  if (o.sources.empty()) {
    for (const SourceParams& s : p.sources) {
      o.sources.emplace_back(s.name, s.topic.empty() ? "/" + s.name : s.topic);
    }
  }
  return o;
}

BagRun bag_to_run(const Bag& bag, const BagRunOptions& options) {
  BagRun out;
  const std::vector<TopicInfo>& topics = bag.topics();
  const auto of_type = [&](const char* type) {
    std::vector<std::size_t> v;
    for (std::size_t i = 0; i < topics.size(); ++i) {
      if (topics[i].type == type) v.push_back(i);
    }
    return v;
  };
  const auto named = [&](const std::string& name, const char* type, const char* what) {
    const std::optional<std::size_t> i = bag.topic(name);
    if (!i) throw BagError(bag.path(), what + std::string(" topic ") + name + ": not in the bag");
    if (topics[*i].type != type) {
      throw BagError(bag.path(), what + std::string(" topic ") + name + " is " + topics[*i].type +
                                     ", need " + type);
    }
    return *i;
  };
  const TransformBuffer tf = read_transforms(bag);

  // Odometry: a topic, else TF.
  std::optional<std::size_t> odom_topic;
  if (options.odom_topic.empty()) {
    const std::vector<std::size_t> odoms = of_type(kOdometry);
    if (odoms.size() > 1) {
      std::string names;
      for (const std::size_t i : odoms) names += " " + topics[i].name;
      throw BagError(bag.path(), "several nav_msgs/Odometry topics (" + names.substr(1) +
                                     "): name one (odom_topic)");
    }
    if (odoms.size() == 1) odom_topic = odoms.front();
  } else if (options.odom_topic != "tf") {
    odom_topic = named(options.odom_topic, kOdometry, "odometry");
  }
  std::vector<OdometryMsg> odom_msgs;
  if (odom_topic) {
    std::size_t n = 0;
    bag.read(
        [&](const BagMessage& m) { odom_msgs.push_back(decoded(bag, m, n++, decode_odometry)); },
        only(bag, {*odom_topic}));
    if (odom_msgs.empty()) {
      throw BagError(bag.path(), "odometry topic " + topics[*odom_topic].name + " has no message");
    }
  }
  out.odom_frame = options.odom_frame;
  if (out.odom_frame.empty()) {
    out.odom_frame = odom_msgs.empty() ? "odom" : odom_msgs.front().header.frame_id;
  }
  out.base_frame = options.base_frame;
  if (out.base_frame.empty()) {
    if (!odom_msgs.empty()) {
      out.base_frame = odom_msgs.front().child_frame_id;
    } else {
      for (const char* f : {"base_footprint", "base_link"}) {
        if (tf.links().count(f) != 0) {
          out.base_frame = f;
          break;
        }
      }
    }
    if (out.base_frame.empty()) {
      throw BagError(bag.path(),
                     "no odometry topic and no base_footprint or base_link in TF: "
                     "name the base frame (base_frame)");
    }
  }

  std::vector<std::pair<std::int64_t, Pose3>> odometry;  // stamp, odom -> base
  if (!odom_msgs.empty()) {
    out.odom_source = topics[*odom_topic].name;
    for (const OdometryMsg& o : odom_msgs) {
      if (o.header.frame_id != out.odom_frame) {
        throw BagError(bag.path(), "odometry topic " + out.odom_source + " is in frame '" +
                                       o.header.frame_id + "', not '" + out.odom_frame + "'");
      }
      Pose3 pose = o.pose;
      if (o.child_frame_id != out.base_frame) {
        const std::optional<Pose3> child_to_base =
            tf.lookup(o.child_frame_id, out.base_frame, o.header.stamp_ns);
        if (!child_to_base) {
          throw BagError(bag.path(), "odometry's child frame '" + o.child_frame_id +
                                         "' and the base frame '" + out.base_frame +
                                         "' are not connected in TF");
        }
        pose = pose * *child_to_base;
      }
      odometry.emplace_back(o.header.stamp_ns, pose);
    }
  } else {
    out.odom_source = "tf";
    const auto it = tf.links().find(out.base_frame);
    if (it == tf.links().end() || it->second.is_static) {
      throw BagError(bag.path(), "no odometry: no nav_msgs/Odometry topic and no moving '" +
                                     out.base_frame + "' frame in /tf");
    }
    for (const std::int64_t t : it->second.stamps_ns) {
      if (const std::optional<Pose3> p = tf.lookup(out.odom_frame, out.base_frame, t, 0)) {
        odometry.emplace_back(t, *p);
      }
    }
    if (odometry.empty()) {
      throw BagError(bag.path(),
                     "TF never connects '" + out.odom_frame + "' to '" + out.base_frame + "'");
    }
  }
  std::stable_sort(odometry.begin(), odometry.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  out.time_origin_ns = odometry.front().first;
  const auto seconds = [&](std::int64_t ns) {
    return 1e-9 * static_cast<double>(ns - out.time_origin_ns);
  };
  for (const auto& [t, p] : odometry) {
    if (!out.run.odometry.empty() && seconds(t) <= out.run.odometry.back().stamp_s) continue;
    out.run.odometry.push_back(Odometry{seconds(t), p});
  }

  // The correction sources.
  std::vector<std::pair<std::string, std::size_t>> sources;  // sensor name, topic
  if (options.sources.empty()) {
    for (std::size_t i = 0; i < topics.size(); ++i) {
      if (topics[i].type == kLaserScan || topics[i].type == kPointCloud2) {
        sources.emplace_back(sensor_name_for(topics[i].name), i);
      }
    }
  } else {
    for (const auto& [name, topic] : options.sources) {
      const std::optional<std::size_t> i = bag.topic(topic);
      if (!i) {
        throw BagError(bag.path(),
                       "source '" + name + "' reads topic " + topic + ", which is not in the bag");
      }
      if (topics[*i].type != kLaserScan && topics[*i].type != kPointCloud2) {
        throw BagError(bag.path(), "source '" + name + "' reads topic " + topic + ", a " +
                                       topics[*i].type + " (need LaserScan or PointCloud2)");
      }
      sources.emplace_back(name, *i);
    }
  }

  // Each source's messages, checked against its frame and first message.
  auto scans = std::make_unique<MemoryScans>();
  struct Pending {
    double stamp_s;
    std::size_t sensor;
    std::variant<Scan2D, PointCloud> data;
  };
  std::vector<Pending> pending;
  for (const auto& [name, topic] : sources) {
    const bool laser = topics[topic].type == kLaserScan;
    std::optional<std::size_t> sensor;  // set by the first usable message
    std::string why_not;
    std::size_t n = 0;
    std::size_t messages = 0;
    bag.read(
        [&](const BagMessage& m) {
          if (!why_not.empty()) return;
          ++messages;
          std::int64_t stamp_ns = 0;
          std::string frame;
          std::variant<Scan2D, PointCloud> data;
          SensorSpec spec;
          if (laser) {
            const LaserScanMsg s = decoded(bag, m, n++, decode_laser_scan);
            stamp_ns = s.header.stamp_ns;
            frame = s.header.frame_id;
            spec.type = SourceParams::Type::kLaser;
            spec.angle_min_rad = s.angle_min;
            spec.angle_increment_rad = s.angle_increment;
            spec.beams = s.ranges.size();
            spec.range_min_m = s.range_min;
            spec.range_max_m = s.range_max;
            Scan2D scan = empty_scan(spec, 0.0);
            scan.ranges_m = s.ranges;
            data = std::move(scan);
          } else {
            const PointCloud2Msg c = decoded(bag, m, n++, decode_point_cloud2);
            stamp_ns = c.header.stamp_ns;
            frame = c.header.frame_id;
            spec.type = SourceParams::Type::kPointCloud;
            PointCloud cloud;
            try {
              cloud.points = cloud_points(c);
            } catch (const CdrError& e) {
              throw BagError(bag.path(), "topic " + topics[topic].name + ", message " +
                                             std::to_string(n - 1) + ": " + e.what());
            }
            data = std::move(cloud);
          }
          if (!sensor) {
            if (!tf.descends_from(frame, out.base_frame)) {
              why_not = "its frame '" + frame + "' is not on the robot (not below '" +
                        out.base_frame + "' in TF)";
              return;
            }
            const std::optional<Pose3> extrinsic = tf.lookup(out.base_frame, frame, stamp_ns);
            if (!extrinsic) {
              why_not = "no transform from '" + out.base_frame + "' to its frame '" + frame +
                        "' near its first message";
              return;
            }
            spec.name = name;
            spec.base_to_sensor = *extrinsic;
            spec.pattern = laser ? "laserscan" : "pointcloud2";
            sensor = out.run.sensors.size();
            out.run.sensors.push_back(spec);
          }
          const SensorSpec& have = out.run.sensors[*sensor];
          if (laser && (spec.beams != have.beams || spec.beams == 0)) {
            ++out.dropped_messages;  // another geometry: this sensor cannot hold it
            return;
          }
          std::visit(
              [&](auto& d) {
                d.stamp_s = seconds(stamp_ns);
                d.sensor = name;
              },
              data);
          pending.push_back(Pending{seconds(stamp_ns), *sensor, std::move(data)});
        },
        only(bag, {topic}));
    if (!why_not.empty()) {
      if (!options.sources.empty()) {
        throw BagError(bag.path(),
                       "source '" + name + "' (topic " + topics[topic].name + "): " + why_not);
      }
      out.skipped.emplace_back(topics[topic].name, why_not);
      continue;
    }
    if (!sensor) {
      out.skipped.emplace_back(topics[topic].name, "no message");
      continue;
    }
    SensorSpec& spec = out.run.sensors[*sensor];
    const double span = out.run.odometry.empty() ? 0.0 : out.run.duration_s();
    spec.rate_hz = span > 0 ? static_cast<double>(messages) / span : 10.0;
    out.used.emplace_back(name, topics[topic].name);
  }
  if (out.run.sensors.empty()) {
    std::string why;
    for (const auto& [t, w] : out.skipped) why += "; " + t + ": " + w;
    throw BagError(bag.path(), "no LaserScan or PointCloud2 topic to localize with" +
                                   (why.empty() ? std::string() : " (" + why.substr(2) + ")"));
  }
  std::stable_sort(pending.begin(), pending.end(),
                   [](const Pending& a, const Pending& b) { return a.stamp_s < b.stamp_s; });
  for (Pending& p : pending) {
    out.run.scans.push_back(ScanRecord{p.stamp_s, p.sensor, ""});
    scans->data.push_back(std::move(p.data));
  }

  // IMU: roll and pitch of the base.
  std::optional<std::size_t> imu;
  if (options.imu_topic.empty()) {
    const std::vector<std::size_t> imus = of_type(kImu);
    if (imus.size() == 1) imu = imus.front();
  } else if (options.imu_topic != "none") {
    imu = named(options.imu_topic, kImu, "IMU");
  }
  if (imu) {
    std::size_t n = 0;
    std::string why_not;
    bag.read(
        [&](const BagMessage& m) {
          if (!why_not.empty()) return;
          const ImuMsg msg = decoded(bag, m, n++, decode_imu);
          if (!msg.has_orientation) {
            why_not = "it has no orientation (orientation_covariance[0] = -1)";
            return;
          }
          const std::optional<Pose3> base_to_imu =
              tf.lookup(out.base_frame, msg.header.frame_id, msg.header.stamp_ns);
          if (!base_to_imu) {
            why_not = "no transform from '" + out.base_frame + "' to its frame '" +
                      msg.header.frame_id + "'";
            return;
          }
          const Pose3 world_to_base =
              Pose3(Eigen::Vector3d::Zero(), msg.orientation) * base_to_imu->inverse();
          const Rpy r = world_to_base.rpy();
          out.run.imu.push_back(Inclination{seconds(msg.header.stamp_ns), r.roll_rad, r.pitch_rad});
        },
        only(bag, {*imu}));
    if (why_not.empty()) {
      std::stable_sort(
          out.run.imu.begin(), out.run.imu.end(),
          [](const Inclination& a, const Inclination& b) { return a.stamp_s < b.stamp_s; });
      out.imu_topic = topics[*imu].name;
    } else {
      if (!options.imu_topic.empty()) {
        throw BagError(bag.path(), "IMU topic " + topics[*imu].name + ": " + why_not);
      }
      out.run.imu.clear();
      out.skipped.emplace_back(topics[*imu].name, why_not);
    }
  }
  out.run.world = bag.path().string();
  out.scans = std::move(scans);
  return out;
}

nlohmann::json summary_json(const Bag& bag, const BagSummary& summary) {
  using nlohmann::json;
  json topics = json::array();
  for (const TopicInfo& t : summary.topics) {
    topics.push_back({{"name", t.name},
                      {"type", t.type},
                      {"serialization_format", t.serialization_format},
                      {"count", t.count},
                      {"metadata_count", t.metadata_count ? json(*t.metadata_count) : json()},
                      {"decoded", is_known_type(t.type)}});
  }
  json frames = json::array();
  for (const auto& [child, link] : summary.tf.links()) {
    frames.push_back({{"frame", child},
                      {"parent", link.parent},
                      {"static", link.is_static},
                      {"samples", link.stamps_ns.size()}});
  }
  json files = json::array();
  for (const auto& f : bag.files()) files.push_back(f.string());
  return {{"bag", bag.path().string()},
          {"storage", bag.storage_identifier()},
          {"files", files},
          {"topics", topics},
          {"messages", summary.messages},
          {"start_ns", summary.start_ns},
          {"duration_s", summary.duration_s()},
          {"frames", frames},
          {"unknown_types", summary.unknown_types}};
}

nlohmann::json bag_run_json(const BagRun& run) {
  using nlohmann::json;
  json sources = json::array();
  for (const auto& [sensor, topic] : run.used)
    sources.push_back({{"sensor", sensor}, {"topic", topic}});
  json skipped = json::array();
  for (const auto& [topic, why] : run.skipped) skipped.push_back({{"topic", topic}, {"why", why}});
  return {{"base_frame", run.base_frame},
          {"odom_frame", run.odom_frame},
          {"odometry", run.odom_source},
          {"imu", run.imu_topic.empty() ? json() : json(run.imu_topic)},
          {"time_origin_ns", run.time_origin_ns},
          {"sources", sources},
          {"skipped", skipped},
          {"dropped_messages", run.dropped_messages},
          {"scans", run.run.scans.size()},
          {"odometry_samples", run.run.odometry.size()},
          {"imu_samples", run.run.imu.size()}};
}

}  // namespace incline::eval::ros
