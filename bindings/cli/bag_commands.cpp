#include "bag_commands.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "incline/eval/bag_run.hpp"
#include "incline/mapping/localizer_config.hpp"
#include "incline/mapping/scan_map.hpp"
#include "json_report.hpp"

namespace incline::cli {
namespace {

using nlohmann::json;

int run_info(const BagOptions& o) {
  const eval::ros::Bag bag = eval::ros::Bag::open(o.bag);
  const eval::ros::BagSummary summary = eval::ros::summarize(bag);
  const json j = eval::ros::summary_json(bag, summary);
  write_json(o.json_out, j);
  std::printf("bag %s: %s, %zu file(s), %zu messages over %.2f s\n", o.bag.c_str(),
              bag.storage_identifier().c_str(), bag.files().size(), summary.messages,
              summary.duration_s());
  std::printf("%-32s %-40s %8s\n", "topic", "type", "count");
  for (const json& t : j["topics"]) {
    std::string note;
    if (!t["metadata_count"].is_null() && t["metadata_count"] != t["count"]) {
      note =
          "  (metadata.yaml says " + std::to_string(t["metadata_count"].get<std::uint64_t>()) + ")";
    }
    if (!t["decoded"].get<bool>()) note += "  (not decoded: skipped)";
    std::printf("%-32s %-40s %8llu%s\n", t["name"].get<std::string>().c_str(),
                t["type"].get<std::string>().c_str(),
                static_cast<unsigned long long>(t["count"].get<std::uint64_t>()), note.c_str());
  }
  if (!j["frames"].empty()) {
    std::printf("TF frames (frame <- parent):\n");
    for (const json& f : j["frames"]) {
      std::printf("  %-28s <- %-24s %s\n", f["frame"].get<std::string>().c_str(),
                  f["parent"].get<std::string>().c_str(),
                  f["static"].get<bool>()
                      ? "static"
                      : (std::to_string(f["samples"].get<std::size_t>()) + " samples").c_str());
    }
  }
  return 0;
}

eval::ros::BagRunOptions run_options(const BagOptions& o) {
  eval::ros::BagRunOptions b;
  b.base_frame = o.base_frame;
  b.odom_frame = o.odom_frame;
  b.odom_topic = o.odom_topic;
  b.imu_topic = o.imu_topic;
  if (!o.config.empty()) b = eval::ros::with_config(b, mapping::load_localizer_params(o.config));
  return b;
}

int run_convert(const BagOptions& o) {
  const eval::ros::Bag bag = eval::ros::Bag::open(o.bag);
  eval::ros::BagRun br = eval::ros::bag_to_run(bag, run_options(o));
  eval::write_run(br.run, *br.scans, o.out);
  const json b = eval::ros::bag_run_json(br);
  write_json(o.json_out, b);
  print_bag_conversion(b);
  std::printf("wrote run %s: %.1f s, %zu odometry, %zu IMU, %zu scans (time 0 = %lld ns)\n",
              o.out.c_str(), br.run.duration_s(), br.run.odometry.size(), br.run.imu.size(),
              br.run.scans.size(), static_cast<long long>(br.time_origin_ns));
  return 0;
}

int run_map(const BagOptions& o) {
  const eval::ros::Bag bag = eval::ros::Bag::open(o.bag);
  eval::ros::BagRun br = eval::ros::bag_to_run(bag, run_options(o));
  print_bag_conversion(eval::ros::bag_run_json(br));
  std::vector<eval::StampedPose> odometry;
  for (const Odometry& od : br.run.odometry) odometry.push_back({od.stamp_s, od.odom_to_base});
  std::vector<mapping::PlanarBeam> beams;
  std::size_t scans = 0;
  for (std::size_t i = 0; i < br.run.scans.size(); ++i) {
    const eval::ScanRecord& rec = br.run.scans[i];
    const eval::SensorSpec& sensor = br.run.sensors[rec.sensor];
    if (sensor.type != SourceParams::Type::kLaser) continue;
    const std::optional<Pose3> base = eval::interpolate(odometry, rec.stamp_s);
    if (!base) continue;  // outside the odometry's span
    const Pose3 pose = *base * sensor.base_to_sensor;
    const Scan2D scan = br.scans->laser(i);
    ++scans;
    for (std::size_t k = 0; k < scan.ranges_m.size(); ++k) {
      const float r = scan.ranges_m[k];
      if (!(r >= scan.range_min_m && r <= scan.range_max_m) || r <= 0.0F) continue;
      const double a = scan.angle_min_rad + static_cast<double>(k) * scan.angle_increment_rad;
      const Eigen::Vector3d end = pose * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0);
      beams.push_back({pose.translation().head<2>(), end.head<2>(), true});
    }
  }
  if (beams.empty()) {
    throw std::invalid_argument(o.bag + ": no laser reading within the odometry's span to map");
  }
  mapping::ScanMapParams params;
  params.resolution_m = o.resolution_m;
  params.wall_height_m = o.wall_height_m;
  const mapping::Map map = mapping::scan_map(beams, params);
  mapping::save_map(map, o.out);
  const mapping::GridGeometry& g = map.grid.geometry;
  std::printf(
      "wrote %s: %d x %d cells of %.3f m from %zu scans (%zu beams) at the odometry's "
      "poses; walls %.1f m high\n",
      o.out.c_str(), g.width, g.height, g.resolution_m, scans, beams.size(), o.wall_height_m);
  return 0;
}

void add_selection_options(CLI::App* cmd, BagOptions& o) {
  cmd->add_option("--config", o.config,
                  "localizer YAML: its base_frame, odom_frame and correction_sources.NAME.topic "
                  "pick the frames and topics");
  cmd->add_option("--base-frame", o.base_frame,
                  "the robot's base frame (default: the odometry's child frame)");
  cmd->add_option("--odom-frame", o.odom_frame,
                  "the odometry frame (default: odometry's frame_id)");
  cmd->add_option("--odom-topic", o.odom_topic,
                  "a nav_msgs/Odometry topic, or tf (default: the bag's one Odometry topic, else "
                  "TF)");
  cmd->add_option("--imu-topic", o.imu_topic,
                  "a sensor_msgs/Imu topic, or none (default: the bag's one Imu topic)");
}

}  // namespace

void print_bag_conversion(const nlohmann::json& b) {
  for (const json& s : b["sources"]) {
    std::printf("sensor %s <- %s\n", s["sensor"].get<std::string>().c_str(),
                s["topic"].get<std::string>().c_str());
  }
  for (const json& s : b["skipped"]) {
    std::printf("skipped %s: %s\n", s["topic"].get<std::string>().c_str(),
                s["why"].get<std::string>().c_str());
  }
  std::printf(
      "odometry from %s (%s -> %s)%s\n", b["odometry"].get<std::string>().c_str(),
      b["odom_frame"].get<std::string>().c_str(), b["base_frame"].get<std::string>().c_str(),
      b["imu"].is_null() ? "" : (", inclination from " + b["imu"].get<std::string>()).c_str());
}

void add_bag_commands(CLI::App& app, BagOptions& o, int& exit_code) {
  CLI::App* bag = app.add_subcommand("bag", "ROS 2 bags (SQLite3 .db3 or MCAP), read without ROS");
  bag->require_subcommand(1);

  CLI::App* info =
      bag->add_subcommand("info", "topics, types and counts, duration, and the TF frames of a bag");
  info->add_option("BAG", o.bag, "bag folder (with metadata.yaml) or its .db3 / .mcap file")
      ->required();
  info->add_option("--json", o.json_out, "write the summary as JSON to this file");
  info->callback([&] { exit_code = run_info(o); });

  CLI::App* convert = bag->add_subcommand(
      "convert", "write a bag's scans, clouds, odometry and IMU as a run folder");
  convert->add_option("BAG", o.bag, "bag folder or its .db3 / .mcap file")->required();
  convert->add_option("--out", o.out, "run folder to write")->required();
  convert->add_option("--json", o.json_out, "write what was used and skipped as JSON");
  add_selection_options(convert, o);
  convert->callback([&] { exit_code = run_convert(o); });

  CLI::App* map = bag->add_subcommand(
      "map",
      "a flat Nav2 map (PGM + YAML) from a bag's laser scans at its odometry's poses: the map "
      "is in the odometry frame and as good as the odometry (no loop closure)");
  map->add_option("BAG", o.bag, "bag folder or its .db3 / .mcap file")->required();
  map->add_option("--out", o.out, "map YAML to write (its PGM beside it)")->required();
  map->add_option("--resolution", o.resolution_m, "cell size, m")
      ->check(CLI::Range(0.005, 10.0))
      ->capture_default_str();
  map->add_option("--wall-height", o.wall_height_m,
                  "height of the walls the occupied cells become when the map loads, m")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  add_selection_options(map, o);
  map->callback([&] { exit_code = run_map(o); });
}

}  // namespace incline::cli
