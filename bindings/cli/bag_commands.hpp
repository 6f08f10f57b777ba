#pragma once
// `incline bag info`, `incline bag convert`, `incline bag map`: ROS 2 bags
// (SQLite3 or MCAP) read without ROS.

#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace incline::cli {

struct BagOptions {
  std::string bag;
  std::string json_out;
  std::string out;
  std::string config;
  std::string base_frame, odom_frame, odom_topic, imu_topic;
  double resolution_m{0.05};
  double wall_height_m{2.0};
};

/// Prints what a bag conversion used and skipped (`bag_run_json`).
void print_bag_conversion(const nlohmann::json& conversion);

/// Adds the `bag` command group to `app`; the chosen command sets `exit_code`.
void add_bag_commands(CLI::App& app, BagOptions& options, int& exit_code);

}  // namespace incline::cli
