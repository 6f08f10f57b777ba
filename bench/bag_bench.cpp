// How fast ROS 2 bags decode: the CDR of each message type a replay reads,
// in bytes of CDR per second on one core (the bar: >= 200 MB/s, so
// that reading a bag is never what limits a replay), and a whole bag read
// from SQLite. The real bags of ../shared/data/bags when present; a
// synthetic 3D-lidar cloud (OS1-64 sized) always.
//
//   build/bench/bag_bench --benchmark_format=json

#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "incline/eval/cdr.hpp"
#include "incline/eval/rosbag.hpp"

namespace {

namespace fs = std::filesystem;
using incline::eval::ros::Bag;
using incline::eval::ros::BagMessage;
using Bytes = std::vector<std::byte>;

const fs::path kNeato =
    fs::path(INCLINE_SHARED_DATA_DIR) / "bags" / "danpark13_neato_obstacle_avoider";

/// Every message of the Neato bag by type, copied out of the bag.
const std::map<std::string, std::vector<Bytes>>& neato_messages() {
  static const std::map<std::string, std::vector<Bytes>> messages = [] {
    std::map<std::string, std::vector<Bytes>> m;
    if (!fs::exists(kNeato)) return m;
    const Bag bag = Bag::open(kNeato);
    bag.read([&](const BagMessage& msg) {
      m[bag.topics()[msg.topic].type].emplace_back(msg.data.begin(), msg.data.end());
    });
    return m;
  }();
  return messages;
}

template <typename Decode>
void decode_all(benchmark::State& state, const std::string& type, Decode decode) {
  const auto& all = neato_messages();
  const auto it = all.find(type);
  if (it == all.end()) {
    state.SkipWithError(("shared data absent: " + kNeato.string()).c_str());
    return;
  }
  std::size_t bytes = 0;
  for (const Bytes& b : it->second) bytes += b.size();
  for (auto _ : state) {
    for (const Bytes& b : it->second) benchmark::DoNotOptimize(decode(b));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.counters["messages"] = static_cast<double>(it->second.size());
}

void BM_DecodeLaserScan(benchmark::State& state) {
  decode_all(state, "sensor_msgs/msg/LaserScan",
             [](const Bytes& b) { return incline::eval::ros::decode_laser_scan(b).ranges.size(); });
}
BENCHMARK(BM_DecodeLaserScan);

void BM_DecodeOdometry(benchmark::State& state) {
  decode_all(state, "nav_msgs/msg/Odometry",
             [](const Bytes& b) { return incline::eval::ros::decode_odometry(b).pose.x(); });
}
BENCHMARK(BM_DecodeOdometry);

void BM_DecodeTf(benchmark::State& state) {
  decode_all(state, "tf2_msgs/msg/TFMessage",
             [](const Bytes& b) { return incline::eval::ros::decode_tf_message(b).size(); });
}
BENCHMARK(BM_DecodeTf);

void BM_DecodeNeatoCloud(benchmark::State& state) {
  decode_all(state, "sensor_msgs/msg/PointCloud2", [](const Bytes& b) {
    return incline::eval::ros::cloud_points(incline::eval::ros::decode_point_cloud2(b)).size();
  });
}
BENCHMARK(BM_DecodeNeatoCloud);

/// An OS1-64-sized cloud (64 x 1024 points, x y z float32 at 0/4/8, then
/// 36 more bytes of other fields: 48-byte points, 3 MB a message).
Bytes lidar_cloud() {
  Bytes out(4, std::byte{0});
  out[1] = std::byte{1};  // CDR, little endian
  const auto put = [&](const void* p, std::size_t n, std::size_t align) {
    while ((out.size() - 4) % align != 0) out.push_back(std::byte{0});
    const std::size_t at = out.size();
    out.resize(at + n);
    std::memcpy(out.data() + at, p, n);
  };
  const auto u32 = [&](std::uint32_t v) { put(&v, 4, 4); };
  const auto str = [&](const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    put(s.c_str(), s.size() + 1, 1);
  };
  u32(0);
  u32(0);
  str("os_lidar");
  u32(64);
  u32(1024);
  u32(3);
  for (std::uint32_t k = 0; k < 3; ++k) {
    str(std::string(1, static_cast<char>('x' + k)));
    u32(4 * k);
    const std::uint8_t f32 = 7;
    put(&f32, 1, 1);
    u32(1);
  }
  const std::uint8_t no = 0;
  put(&no, 1, 1);
  u32(48);
  u32(48 * 1024);
  const std::uint32_t n = 64 * 1024 * 48;
  u32(n);
  std::vector<float> data(n / 4, 1.5F);
  put(data.data(), n, 1);
  put(&no, 1, 1);
  return out;
}

void BM_DecodeLidarCloud(benchmark::State& state) {
  const Bytes cloud = lidar_cloud();
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        incline::eval::ros::cloud_points(incline::eval::ros::decode_point_cloud2(cloud)).size());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * cloud.size()));
}
BENCHMARK(BM_DecodeLidarCloud)->Unit(benchmark::kMillisecond);

/// The whole Neato bag through SQLite, every message's bytes visited.
void BM_ReadNeatoBag(benchmark::State& state) {
  if (!fs::exists(kNeato)) {
    state.SkipWithError(("shared data absent: " + kNeato.string()).c_str());
    return;
  }
  const Bag bag = Bag::open(kNeato);
  std::size_t bytes = 0;
  for (auto _ : state) {
    bytes = 0;
    bag.read([&](const BagMessage& m) { bytes += m.data.size(); });
    benchmark::DoNotOptimize(bytes);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_ReadNeatoBag)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
