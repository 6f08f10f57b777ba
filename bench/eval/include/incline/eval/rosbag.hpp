#pragma once
/// \file
/// ROS 2 bags (rosbag2) read without ROS: a bag folder (`metadata.yaml` and
/// its storage files) or one storage file, SQLite3 (`.db3`, Debian's
/// libsqlite3, opened read-only and immutable so that nothing is written
/// beside it) or MCAP (`.mcap`, read against the MCAP specification:
/// chunked or not, chunks uncompressed, zstd or lz4, CRCs checked where
/// written). The messages come out as their CDR bytes; `cdr.hpp` decodes the
/// types a localizer needs.
///
/// Every malformed bag is a BagError naming the file: a missing or invalid
/// metadata.yaml, wrong magic, a truncated file, a record or chunk whose
/// declared size the file cannot hold, a failed decompression or CRC.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace incline::eval::ros {

/// A bag that cannot be read; the message names the file.
class BagError : public std::runtime_error {
 public:
  BagError(const std::filesystem::path& file, const std::string& what)
      : std::runtime_error(file.string() + ": " + what) {}
};

/// One topic of a bag.
struct TopicInfo {
  std::string name;
  std::string type;                  ///< e.g. sensor_msgs/msg/LaserScan
  std::string serialization_format;  ///< cdr for every ROS 2 bag
  std::uint64_t count{0};            ///< messages in the storage files
  /// What metadata.yaml says (where the bag has one and lists the topic).
  std::optional<std::uint64_t> metadata_count;
};

/// One message as stored.
struct BagMessage {
  std::size_t topic{0};             ///< index into Bag::topics()
  std::int64_t log_time_ns{0};      ///< when the recorder received it
  std::span<const std::byte> data;  ///< CDR bytes, valid during the callback
};

/// The storage of one file (SQLite3 or MCAP).
class BagStorage {
 public:
  virtual ~BagStorage() = default;
  /// Topics in the file, with their message counts.
  [[nodiscard]] virtual std::vector<TopicInfo> topics() const = 0;
  /// Calls `fn(topic name, log time, bytes)` for every message (of the
  /// topics named in `only`, when not empty: SQLite then reads no other
  /// row), in the file's order (time order for SQLite; MCAP: record order,
  /// which rosbag2 writes in time order).
  virtual void read(const std::function<void(const std::string& topic, std::int64_t log_time_ns,
                                             std::span<const std::byte> data)>& fn,
                    const std::vector<std::string>& only = {}) const = 0;
  [[nodiscard]] virtual const std::filesystem::path& file() const = 0;
};

/// Opens a storage file by its magic (SQLite's "SQLite format 3", MCAP's
/// "\x89MCAP0\r\n"). Throws BagError.
std::unique_ptr<BagStorage> open_storage(const std::filesystem::path& file);

/// A bag: its storage files in order and the topics across them.
class Bag {
 public:
  /// `path`: a bag folder (its metadata.yaml is required and names the
  /// files) or one `.db3`/`.mcap` file (a metadata.yaml beside it is read
  /// for the counts when it lists the file). Throws BagError.
  static Bag open(const std::filesystem::path& path);

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] const std::string& storage_identifier() const { return storage_; }
  [[nodiscard]] const std::vector<std::filesystem::path>& files() const { return files_; }
  [[nodiscard]] const std::vector<TopicInfo>& topics() const { return topics_; }
  /// The index of the topic named `name`, if the bag has it.
  [[nodiscard]] std::optional<std::size_t> topic(const std::string& name) const;
  /// Messages of every topic (or those with `wanted[topic]` true), file by
  /// file in each file's order.
  void read(const std::function<void(const BagMessage&)>& fn,
            const std::vector<bool>& wanted = {}) const;

 private:
  std::filesystem::path path_;
  std::string storage_;
  std::vector<std::filesystem::path> files_;
  std::vector<std::unique_ptr<BagStorage>> storages_;
  std::vector<TopicInfo> topics_;
};

/// The largest record, chunk or blob a reader accepts (declared sizes above
/// it are refused before anything is allocated).
inline constexpr std::uint64_t kMaxBagRecordBytes = 1ULL << 31;

}  // namespace incline::eval::ros
