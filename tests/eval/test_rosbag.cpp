// ROS 2 bags without ROS: CDR decoding (messages written here byte by byte,
// every prefix and many corruptions of them), MCAP files written here with
// and without compression, and the real bags of ../shared/data/bags (skipped
// when absent): their counts, scans, clouds, TF and odometry checked
// against what the recordings hold.

#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "incline/eval/bag_run.hpp"
#include "incline/eval/cdr.hpp"
#include "incline/eval/rosbag.hpp"

namespace incline::eval::ros {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::byte>;

/// Writes CDR as a ROS 2 publisher does (XCDR1, little endian by default).
class CdrWriter {
 public:
  explicit CdrWriter(bool big_endian = false) : big_(big_endian) {
    out_ = {std::byte{0}, std::byte{big_endian ? std::uint8_t{0} : std::uint8_t{1}}, std::byte{0},
            std::byte{0}};
  }
  template <typename T>
  CdrWriter& put(T v) {
    align(sizeof(T));
    std::array<std::byte, sizeof(T)> raw{};
    std::memcpy(raw.data(), &v, sizeof(T));
    if (big_) std::reverse(raw.begin(), raw.end());
    out_.insert(out_.end(), raw.begin(), raw.end());
    return *this;
  }
  CdrWriter& str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    for (const char c : s) out_.push_back(static_cast<std::byte>(c));
    out_.push_back(std::byte{0});
    return *this;
  }
  CdrWriter& header(std::int32_t sec, std::uint32_t nsec, const std::string& frame) {
    return put(sec).put(nsec).str(frame);
  }
  CdrWriter& raw(const Bytes& b) {
    out_.insert(out_.end(), b.begin(), b.end());
    return *this;
  }
  [[nodiscard]] const Bytes& bytes() const { return out_; }

 private:
  void align(std::size_t n) {
    while ((out_.size() - 4) % n != 0) out_.push_back(std::byte{0});
  }
  bool big_;
  Bytes out_;
};

Bytes laser_scan(bool big_endian = false) {
  CdrWriter w(big_endian);
  w.header(100, 500, "laser")
      .put(-1.5F)
      .put(1.5F)
      .put(0.5F)
      .put(0.0F)
      .put(0.1F)
      .put(0.1F)
      .put(20.0F);
  w.put<std::uint32_t>(7);
  for (int i = 0; i < 7; ++i) w.put(static_cast<float>(i) + 0.25F);
  w.put<std::uint32_t>(0);
  return w.bytes();
}

/// A cloud of `n` points: x, y, z float64 after a 4-byte intensity, point step 32.
Bytes point_cloud(std::uint32_t n, std::uint32_t data_bytes) {
  CdrWriter w;
  w.header(7, 0, "lidar").put<std::uint32_t>(1).put<std::uint32_t>(n);
  w.put<std::uint32_t>(4);
  const std::array<std::pair<const char*, std::uint32_t>, 4> fields{
      {{"intensity", 0}, {"x", 8}, {"y", 16}, {"z", 24}}};
  for (const auto& [name, offset] : fields) {
    w.str(name).put<std::uint32_t>(offset).put<std::uint8_t>(std::string(name) == "intensity" ? 7
                                                                                              : 8);
    w.put<std::uint32_t>(1);
  }
  w.put<std::uint8_t>(0).put<std::uint32_t>(32).put<std::uint32_t>(32 * n);
  w.put<std::uint32_t>(data_bytes);
  Bytes data(data_bytes);
  for (std::uint32_t i = 0; i < n && 32 * (i + 1) <= data_bytes; ++i) {
    const std::array<double, 3> xyz{1.0 + i, -2.0 * i, 0.5};
    std::memcpy(data.data() + 32 * i + 8, xyz.data(), 24);
  }
  w.raw(data).put<std::uint8_t>(1);
  return w.bytes();
}

Bytes odometry() {
  CdrWriter w;
  w.header(3, 0, "odom").str("base_footprint");
  w.put(1.0).put(2.0).put(0.0);                                 // position
  w.put(0.0).put(0.0).put(std::sin(0.25)).put(std::cos(0.25));  // yaw 0.5
  for (int i = 0; i < 36 + 6 + 36; ++i) w.put(0.0);
  return w.bytes();
}

Bytes tf_message() {
  CdrWriter w;
  w.put<std::uint32_t>(2);
  w.header(1, 0, "odom")
      .str("base_link")
      .put(1.0)
      .put(0.0)
      .put(0.0)
      .put(0.0)
      .put(0.0)
      .put(0.0)
      .put(1.0);
  w.header(1, 0, "base_link")
      .str("laser")
      .put(0.1)
      .put(0.0)
      .put(0.2)
      .put(0.0)
      .put(0.0)
      .put(1.0)
      .put(0.0);
  return w.bytes();
}

Bytes imu() {
  CdrWriter w;
  w.header(2, 0, "imu");
  w.put(std::sin(0.05)).put(0.0).put(0.0).put(std::cos(0.05));  // roll 0.1
  for (int i = 0; i < 9 + 3 + 9 + 3 + 9; ++i) w.put(0.0);
  return w.bytes();
}

TEST(Cdr, DecodesALaserScanInBothByteOrders) {
  for (const bool big : {false, true}) {
    const LaserScanMsg m = decode_laser_scan(laser_scan(big));
    EXPECT_EQ(m.header.stamp_ns, 100'000'000'500LL);
    EXPECT_EQ(m.header.frame_id, "laser");
    EXPECT_FLOAT_EQ(m.angle_min, -1.5F);
    EXPECT_FLOAT_EQ(m.angle_increment, 0.5F);
    EXPECT_FLOAT_EQ(m.range_max, 20.0F);
    ASSERT_EQ(m.ranges.size(), 7U);
    EXPECT_FLOAT_EQ(m.ranges[6], 6.25F);
    EXPECT_TRUE(m.intensities.empty());
  }
}

TEST(Cdr, DecodesOdometryTfAndImu) {
  const OdometryMsg o = decode_odometry(odometry());
  EXPECT_EQ(o.header.frame_id, "odom");
  EXPECT_EQ(o.child_frame_id, "base_footprint");
  EXPECT_DOUBLE_EQ(o.pose.x(), 1.0);
  EXPECT_NEAR(o.pose.yaw(), 0.5, 1e-12);
  const std::vector<TransformMsg> tf = decode_tf_message(tf_message());
  ASSERT_EQ(tf.size(), 2U);
  EXPECT_EQ(tf[1].header.frame_id, "base_link");
  EXPECT_EQ(tf[1].child_frame_id, "laser");
  EXPECT_NEAR(std::abs(tf[1].transform.yaw()), M_PI, 1e-12);
  const ImuMsg i = decode_imu(imu());
  EXPECT_TRUE(i.has_orientation);
  EXPECT_NEAR(Pose3(Eigen::Vector3d::Zero(), i.orientation).rpy().roll_rad, 0.1, 1e-12);
}

TEST(Cdr, ReadsFloat64PointsAtAnyOffset) {
  const PointCloud2Msg c = decode_point_cloud2(point_cloud(3, 96));
  EXPECT_EQ(c.width * c.height, 3U);
  const std::vector<Eigen::Vector3f> p = cloud_points(c);
  ASSERT_EQ(p.size(), 3U);
  EXPECT_FLOAT_EQ(p[2].x(), 3.0F);
  EXPECT_FLOAT_EQ(p[2].y(), -4.0F);
  EXPECT_FLOAT_EQ(p[2].z(), 0.5F);
}

TEST(Cdr, ACloudWhoseDataIsShorterThanItsPointsIsRefused) {
  try {
    (void)decode_point_cloud2(point_cloud(3, 64));
    FAIL() << "a cloud of 3 x 32 bytes with 64 bytes of data was accepted";
  } catch (const CdrError& e) {
    EXPECT_NE(std::string(e.what()).find("data has 64 bytes, shorter than"), std::string::npos)
        << e.what();
  }
}

// Found by libFuzzer (bench/fuzz/run.sh): a cloud of width 0 whose height
// claimed 1.4 billion rows of 3.2 MB in 660 bytes of data was accepted, and
// took 10 s to walk row by empty row. Refused now, and no points are no
// points at once.
TEST(Cdr, RowsClaimedPastTheDataAreRefusedWhateverTheWidth) {
  CdrWriter w;
  w.header(7, 0, "lidar").put<std::uint32_t>(1'439'239'571U).put<std::uint32_t>(0);
  w.put<std::uint32_t>(1).str("x").put<std::uint32_t>(0).put<std::uint8_t>(7).put<std::uint32_t>(1);
  w.put<std::uint8_t>(0).put<std::uint32_t>(20).put<std::uint32_t>(3'211'924U);
  w.put<std::uint32_t>(4).raw(Bytes(4)).put<std::uint8_t>(1);
  try {
    (void)decode_point_cloud2(w.bytes());
    FAIL() << "accepted";
  } catch (const CdrError& e) {
    EXPECT_NE(std::string(e.what()).find("shorter than height 1439239571"), std::string::npos)
        << e.what();
  }
  PointCloud2Msg c = decode_point_cloud2(point_cloud(3, 96));
  c.width = 0;
  EXPECT_TRUE(cloud_points(c).empty());
}

TEST(Cdr, ALyingSequenceCountAllocatesNothing) {
  CdrWriter w;
  w.header(0, 0, "laser");
  for (int i = 0; i < 7; ++i) w.put(0.0F);
  w.put<std::uint32_t>(0xFFFFFFF0U);  // ranges: 4 billion floats in a few bytes
  try {
    (void)decode_laser_scan(w.bytes());
    FAIL() << "accepted";
  } catch (const CdrError& e) {
    EXPECT_NE(std::string(e.what()).find("LaserScan.ranges: declares"), std::string::npos)
        << e.what();
  }
}

/// Every prefix of every message, and thousands of random corruptions, end
/// in a decoded message or a CdrError: never a crash or a read past the end
/// (the sanitizer builds check the second).
TEST(Cdr, EveryTruncationAndCorruptionIsAnErrorOrAMessage) {
  const std::vector<std::pair<std::string, Bytes>> messages{{"laser", laser_scan()},
                                                            {"cloud", point_cloud(3, 96)},
                                                            {"odometry", odometry()},
                                                            {"tf", tf_message()},
                                                            {"imu", imu()}};
  const auto decode_any = [](const std::string& kind, const Bytes& b) {
    if (kind == "laser") (void)decode_laser_scan(b);
    if (kind == "cloud") (void)cloud_points(decode_point_cloud2(b));
    if (kind == "odometry") (void)decode_odometry(b);
    if (kind == "tf") (void)decode_tf_message(b);
    if (kind == "imu") (void)decode_imu(b);
  };
  std::mt19937 rng(7);
  for (const auto& [kind, full] : messages) {
    EXPECT_NO_THROW(decode_any(kind, full)) << kind;
    for (std::size_t n = 0; n < full.size(); ++n) {
      const Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
      EXPECT_THROW(decode_any(kind, cut), CdrError) << kind << " cut to " << n << " bytes";
    }
    std::size_t errors = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      Bytes b = full;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips; ++f) b[rng() % b.size()] = static_cast<std::byte>(rng() & 0xFF);
      try {
        decode_any(kind, b);
      } catch (const CdrError&) {
        ++errors;
      }
    }
    EXPECT_GT(errors, 0U) << kind << ": no corruption was ever noticed";
  }
}

TEST(Cdr, AnEncapsulationOtherThanPlainCdrIsRefused) {
  Bytes b = laser_scan();
  b[1] = std::byte{0x07};  // XCDR2 delimited
  EXPECT_THROW((void)decode_laser_scan(b), CdrError);
}

// ---- MCAP written here -----------------------------------------------------

/// Writes MCAP records (mcap.dev/spec), the chunks compressed as asked.
class McapWriter {
 public:
  explicit McapWriter(std::string compression) : compression_(std::move(compression)) {
    const unsigned char magic[] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
    for (const unsigned char c : magic) file_.push_back(static_cast<std::byte>(c));
    Bytes h;
    str(h, "ros2");
    str(h, "test");
    record(file_, 0x01, h);
  }
  void channel(std::uint16_t id, const std::string& topic, const std::string& type) {
    Bytes s;
    num<std::uint16_t>(s, id);
    str(s, type);
    str(s, "ros2msg");
    num<std::uint32_t>(s, 0);
    record(chunk_, 0x03, s);
    Bytes c;
    num<std::uint16_t>(c, id);
    num<std::uint16_t>(c, id);
    str(c, topic);
    str(c, "cdr");
    num<std::uint32_t>(c, 0);
    record(chunk_, 0x04, c);
  }
  void message(std::uint16_t channel, std::uint64_t t, const Bytes& data) {
    Bytes m;
    num<std::uint16_t>(m, channel);
    num<std::uint32_t>(m, 0);
    num<std::uint64_t>(m, t);
    num<std::uint64_t>(m, t);
    m.insert(m.end(), data.begin(), data.end());
    record(chunk_, 0x05, m);
  }
  /// Closes the chunk, the data section and the file.
  Bytes finish() {
    Bytes packed = compress(chunk_);
    Bytes c;
    num<std::uint64_t>(c, 0);
    num<std::uint64_t>(c, 0);
    num<std::uint64_t>(c, chunk_.size());
    num<std::uint32_t>(
        c, static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(chunk_.data()),
                                            static_cast<uInt>(chunk_.size()))));
    str(c, compression_);
    num<std::uint64_t>(c, packed.size());
    c.insert(c.end(), packed.begin(), packed.end());
    record(file_, 0x06, c);
    Bytes end;
    num<std::uint32_t>(end, 0);
    record(file_, 0x0F, end);
    Bytes footer;
    num<std::uint64_t>(footer, 0);
    num<std::uint64_t>(footer, 0);
    num<std::uint32_t>(footer, 0);
    record(file_, 0x02, footer);
    const unsigned char magic[] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
    for (const unsigned char ch : magic) file_.push_back(static_cast<std::byte>(ch));
    return file_;
  }

 private:
  template <typename T>
  static void num(Bytes& b, T v) {
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
  }
  static void str(Bytes& b, const std::string& s) {
    num<std::uint32_t>(b, static_cast<std::uint32_t>(s.size()));
    for (const char c : s) b.push_back(static_cast<std::byte>(c));
  }
  static void record(Bytes& b, std::uint8_t op, const Bytes& content) {
    b.push_back(static_cast<std::byte>(op));
    num<std::uint64_t>(b, content.size());
    b.insert(b.end(), content.begin(), content.end());
  }
  Bytes compress(const Bytes& in) const {
    if (compression_ == "zstd") {
      Bytes out(ZSTD_compressBound(in.size()));
      out.resize(ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3));
      return out;
    }
    if (compression_ == "lz4") {
      Bytes out(LZ4F_compressFrameBound(in.size(), nullptr));
      out.resize(LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr));
      return out;
    }
    return in;
  }
  std::string compression_;
  Bytes file_;
  Bytes chunk_;
};

fs::path write_file(const std::string& name, const Bytes& bytes) {
  const fs::path p = fs::temp_directory_path() / ("incline_test_rosbag_" + name);
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  return p;
}

Bytes small_mcap(const std::string& compression) {
  McapWriter w(compression);
  w.channel(1, "/scan", "sensor_msgs/msg/LaserScan");
  w.channel(2, "/odom", "nav_msgs/msg/Odometry");
  for (std::uint64_t i = 0; i < 5; ++i) w.message(1, 1000 + i, laser_scan());
  for (std::uint64_t i = 0; i < 3; ++i) w.message(2, 2000 + i, odometry());
  return w.finish();
}

TEST(Mcap, ReadsChunksUncompressedZstdAndLz4) {
  for (const std::string compression : {"", "zstd", "lz4"}) {
    const fs::path p = write_file("c" + compression + ".mcap", small_mcap(compression));
    const Bag bag = Bag::open(p);
    ASSERT_EQ(bag.topics().size(), 2U) << compression;
    EXPECT_EQ(bag.topics()[0].name, "/scan");
    EXPECT_EQ(bag.topics()[0].type, "sensor_msgs/msg/LaserScan");
    EXPECT_EQ(bag.topics()[0].count, 5U) << compression;
    EXPECT_EQ(bag.topics()[1].count, 3U) << compression;
    std::size_t scans = 0;
    bag.read([&](const BagMessage& m) {
      if (bag.topics()[m.topic].name == "/scan") {
        EXPECT_EQ(decode_laser_scan(m.data).ranges.size(), 7U);
        EXPECT_EQ(m.log_time_ns, static_cast<std::int64_t>(1000 + scans));
        ++scans;
      }
    });
    EXPECT_EQ(scans, 5U) << compression;
  }
}

TEST(Mcap, ReadsOnlyTheTopicsAskedFor) {
  const Bag bag = Bag::open(write_file("only.mcap", small_mcap("lz4")));
  std::vector<bool> wanted(bag.topics().size(), false);
  wanted[*bag.topic("/odom")] = true;
  std::size_t n = 0;
  bag.read(
      [&](const BagMessage& m) {
        EXPECT_EQ(bag.topics()[m.topic].name, "/odom");
        ++n;
      },
      wanted);
  EXPECT_EQ(n, 3U);
  wanted.assign(wanted.size(), false);
  bag.read([&](const BagMessage&) { ADD_FAILURE() << "nothing was asked for"; }, wanted);
}

TEST(Mcap, TruncatedCorruptAndForeignFilesAreErrorsNamingTheFile) {
  const Bytes good = small_mcap("zstd");
  for (const std::size_t n :
       {std::size_t{0}, std::size_t{5}, std::size_t{40}, good.size() / 2, good.size() - 1}) {
    const fs::path p = write_file("cut.mcap", Bytes(good.begin(), good.begin() + n));
    try {
      (void)Bag::open(p);
      FAIL() << "a file cut to " << n << " bytes was read";
    } catch (const BagError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
  Bytes wrong = good;
  wrong[1] = std::byte{'X'};
  EXPECT_THROW((void)Bag::open(write_file("magic.mcap", wrong)), BagError);
  // A flipped byte inside the compressed chunk: zstd or the CRC notices.
  Bytes flipped = good;
  flipped[flipped.size() / 2] ^= std::byte{0x5A};
  EXPECT_THROW((void)Bag::open(write_file("flip.mcap", flipped)), BagError);
}

TEST(Mcap, ChunksAndRecordsDeclaringMoreThanTheFileHoldsAreRefused) {
  Bytes b = small_mcap("");
  // The Header record's length (bytes 9..16) set far past the end.
  const std::uint64_t huge = 1ULL << 40;
  std::memcpy(b.data() + 9, &huge, 8);
  try {
    (void)Bag::open(write_file("huge.mcap", b));
    FAIL() << "accepted";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("declares"), std::string::npos) << e.what();
  }
}

TEST(Bag, AFolderWithoutMetadataAndAFileOfAnotherKindAreErrors) {
  const fs::path dir = fs::temp_directory_path() / "incline_test_rosbag_nometa";
  fs::create_directories(dir);
  try {
    (void)Bag::open(dir);
    FAIL() << "accepted";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("no metadata.yaml"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)Bag::open(write_file("text.db3", Bytes(64, std::byte{'a'}))), BagError);
  EXPECT_THROW((void)Bag::open(dir / "missing.db3"), BagError);
}

TEST(TransformBuffer, InterpolatesAndChainsThroughTheCommonAncestor) {
  TransformBuffer tf;
  tf.add("odom", "base", 0, Pose3::from_xyz_rpy(0, 0, 0, 0, 0, 0), false);
  tf.add("odom", "base", 1'000'000'000, Pose3::from_xyz_rpy(2, 0, 0, 0, 0, 1.0), false);
  tf.add("base", "laser", 0, Pose3::from_xyz_rpy(0.5, 0, 0.2, 0, 0, 0), true);
  tf.finish();
  const std::optional<Pose3> mid = tf.lookup("odom", "laser", 500'000'000);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->yaw(), 0.5, 1e-9);
  EXPECT_NEAR(mid->x(), 1.0 + 0.5 * std::cos(0.5), 1e-9);
  EXPECT_NEAR(mid->z(), 0.2, 1e-9);
  // base -> laser is static: known at any time, even far outside odom's span.
  ASSERT_TRUE(tf.lookup("base", "laser", 99'000'000'000));
  EXPECT_FALSE(tf.lookup("odom", "laser", 99'000'000'000));
  EXPECT_FALSE(tf.lookup("odom", "elsewhere", 0));
  EXPECT_TRUE(tf.descends_from("laser", "base"));
  EXPECT_FALSE(tf.descends_from("odom", "base"));
}

TEST(Bag, SensorNamesFromTopics) {
  EXPECT_EQ(sensor_name_for("/scan"), "scan");
  EXPECT_EQ(sensor_name_for("/velodyne/points"), "velodyne_points");
  EXPECT_EQ(sensor_name_for("/"), "sensor");
}

// ---- the real bags ----------------------------------------------------------

fs::path shared_bag(const std::string& name) {
  return fs::path(INCLINE_SHARED_DATA_DIR) / "bags" / name;
}

#define SKIP_WITHOUT(path) \
  if (!fs::exists(path)) GTEST_SKIP() << "shared data absent: " << (path)

TEST(RealBags, EveryTopicCountMatchesItsMetadata) {
  for (const char* name : {"danpark13_neato_obstacle_avoider", "keyurborad5_tb3_walker",
                           "abitobot_imu_jointstates_mcap"}) {
    const fs::path dir = shared_bag(name);
    SKIP_WITHOUT(dir);
    const Bag bag = Bag::open(dir);
    ASSERT_FALSE(bag.topics().empty()) << name;
    for (const TopicInfo& t : bag.topics()) {
      ASSERT_TRUE(t.metadata_count) << name << " " << t.name;
      EXPECT_EQ(t.count, *t.metadata_count) << name << " " << t.name;
    }
    std::size_t messages = 0;
    bag.read([&](const BagMessage&) { ++messages; });
    std::size_t expected = 0;
    for (const TopicInfo& t : bag.topics()) expected += t.count;
    EXPECT_EQ(messages, expected) << name;
  }
}

TEST(RealBags, TheNeatosScansCloudsTfAndOdometryAreWhatItRecorded) {
  const fs::path dir = shared_bag("danpark13_neato_obstacle_avoider");
  SKIP_WITHOUT(dir);
  const Bag bag = Bag::open(dir);
  EXPECT_EQ(bag.storage_identifier(), "sqlite3");
  std::size_t scans = 0;
  std::size_t clouds = 0;
  std::vector<Pose3> odom;
  bag.read([&](const BagMessage& m) {
    const std::string& type = bag.topics()[m.topic].type;
    if (bag.topics()[m.topic].name == "/scan") {
      const LaserScanMsg s = decode_laser_scan(m.data);
      EXPECT_EQ(s.header.frame_id, "base_laser_link");
      EXPECT_EQ(s.ranges.size(), 361U);  // one degree apart, -pi to pi
      EXPECT_NEAR(s.angle_min, -M_PI, 1e-6);
      EXPECT_NEAR(s.angle_increment, M_PI / 180.0, 1e-6);
      EXPECT_NEAR(s.angle_min + 360 * s.angle_increment, s.angle_max, 1e-4);
      ++scans;
    } else if (type == "sensor_msgs/msg/PointCloud2") {
      const PointCloud2Msg c = decode_point_cloud2(m.data);
      EXPECT_EQ(cloud_points(c).size(), static_cast<std::size_t>(c.width) * c.height);
      EXPECT_EQ(c.point_step, 20U);  // x, y, z, intensity float32 + index int32
      ++clouds;
    } else if (type == "nav_msgs/msg/Odometry") {
      const OdometryMsg o = decode_odometry(m.data);
      EXPECT_EQ(o.header.frame_id, "odom");
      EXPECT_EQ(o.child_frame_id, "base_footprint");
      odom.push_back(o.pose);
    }
  });
  EXPECT_EQ(scans, 153U);
  EXPECT_EQ(clouds, 153U);
  // Only /odom, from SQLite (a WHERE on its topic id).
  std::vector<bool> wanted(bag.topics().size(), false);
  wanted[*bag.topic("/odom")] = true;
  std::size_t only = 0;
  bag.read(
      [&](const BagMessage& m) {
        EXPECT_EQ(bag.topics()[m.topic].name, "/odom");
        ++only;
      },
      wanted);
  EXPECT_EQ(only, 166U);
  ASSERT_EQ(odom.size(), 166U);
  for (std::size_t i = 1; i < odom.size(); ++i) {
    EXPECT_LT((odom[i].translation() - odom[i - 1].translation()).norm(), 0.5)
        << "odometry jumps at message " << i;
  }
  const TransformBuffer tf = read_transforms(bag);
  EXPECT_TRUE(tf.descends_from("base_laser_link", "base_link"));
  EXPECT_TRUE(tf.descends_from("base_link", "base_footprint"));
  EXPECT_EQ(tf.links().at("base_footprint").parent, "odom");
  EXPECT_TRUE(tf.links().at("base_link").is_static);
}

TEST(RealBags, TheNeatoBecomesARunWithItsLaserOnTheRobot) {
  const fs::path dir = shared_bag("danpark13_neato_obstacle_avoider");
  SKIP_WITHOUT(dir);
  BagRunOptions o;
  o.sources = {{"scan", "/scan"}};
  const BagRun r = bag_to_run(Bag::open(dir), o);
  EXPECT_EQ(r.base_frame, "base_footprint");
  EXPECT_EQ(r.odom_frame, "odom");
  EXPECT_EQ(r.odom_source, "/odom");
  ASSERT_EQ(r.run.sensors.size(), 1U);
  const SensorSpec& s = r.run.sensors[0];
  EXPECT_EQ(s.beams, 361U);
  EXPECT_NEAR(s.base_to_sensor.z(), 0.166, 1e-6);  // /tf_static: base_link -> base_laser_link
  EXPECT_NEAR(std::abs(s.base_to_sensor.yaw()), M_PI, 1e-6);
  EXPECT_EQ(r.run.scans.size(), 153U);
  EXPECT_EQ(r.run.odometry.size(), 166U);
  EXPECT_DOUBLE_EQ(r.run.odometry.front().stamp_s, 0.0);
  EXPECT_EQ(r.scans->laser(0).ranges_m.size(), 361U);
  // The projected cloud is in the odom frame: not a sensor on the robot.
  const BagRun all = bag_to_run(Bag::open(dir));
  ASSERT_FALSE(all.skipped.empty());
  EXPECT_EQ(all.skipped[0].first, "/projected_stable_scan");
}

TEST(RealBags, TheTurtlebotsImuGivesLevelRollAndPitch) {
  const fs::path dir = shared_bag("keyurborad5_tb3_walker");
  SKIP_WITHOUT(dir);
  const BagRun r = bag_to_run(Bag::open(dir));
  EXPECT_EQ(r.imu_topic, "/imu");
  ASSERT_GT(r.run.imu.size(), 1000U);
  for (const Inclination& i : r.run.imu) {
    EXPECT_LT(std::abs(i.roll_rad), 0.05);  // Gazebo's flat world
    EXPECT_LT(std::abs(i.pitch_rad), 0.05);
  }
  const TransformBuffer tf = read_transforms(Bag::open(dir));
  EXPECT_TRUE(tf.descends_from("base_scan", "base_footprint"));
  std::size_t statics = 0;
  for (const auto& [child, link] : tf.links()) statics += link.is_static ? 1 : 0;
  EXPECT_EQ(statics, 10U);  // /tf_static: one message of 10 transforms
}

TEST(RealBags, TheJazzyMcapDecodesItsImu) {
  const fs::path dir = shared_bag("abitobot_imu_jointstates_mcap");
  SKIP_WITHOUT(dir);
  const Bag bag = Bag::open(dir);
  EXPECT_EQ(bag.storage_identifier(), "mcap");
  std::size_t n = 0;
  std::int64_t last = 0;
  bag.read([&](const BagMessage& m) {
    if (bag.topics()[m.topic].name != "/imu/data") return;
    const ImuMsg i = decode_imu(m.data);
    if (i.has_orientation) {
      EXPECT_NEAR(i.orientation.norm(), 1.0, 1e-6);
    }
    EXPECT_GE(m.log_time_ns, last);
    last = m.log_time_ns;
    ++n;
  });
  EXPECT_EQ(n, 4712U);
}

TEST(RealBags, ATruncatedDb3IsAnErrorNamingIt) {
  const fs::path db = shared_bag("danpark13_neato_obstacle_avoider") / "obstacle-avoider_0.db3";
  SKIP_WITHOUT(db);
  std::ifstream in(db, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Bytes all(text.size());
  std::memcpy(all.data(), text.data(), text.size());
  for (const std::size_t n : {std::size_t{100}, std::size_t{4096}, all.size() / 2}) {
    const fs::path p = write_file("cut.db3", Bytes(all.begin(), all.begin() + n));
    try {
      const Bag bag = Bag::open(p);
      bag.read([](const BagMessage&) {});
      FAIL() << "a db3 cut to " << n << " bytes was read whole";
    } catch (const BagError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace incline::eval::ros
