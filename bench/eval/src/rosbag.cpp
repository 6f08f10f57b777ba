#include "incline/eval/rosbag.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>

#include "rosbag_storage.hpp"

namespace incline::eval::ros {
namespace {

namespace fs = std::filesystem;

/// What a bag folder's metadata.yaml says.
struct Metadata {
  std::string storage;
  std::vector<fs::path> files;
  std::vector<std::pair<std::string, std::uint64_t>> counts;  ///< topic -> message_count
};

Metadata read_metadata(const fs::path& yaml) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml.string());
  } catch (const YAML::BadFile&) {
    throw BagError(yaml, "cannot read");
  } catch (const YAML::Exception& e) {
    throw BagError(yaml, std::string("invalid YAML: ") + e.what());
  }
  const YAML::Node info = root["rosbag2_bagfile_information"];
  if (!info || !info.IsMap()) {
    throw BagError(yaml, "no 'rosbag2_bagfile_information' map: not a rosbag2 metadata file");
  }
  Metadata m;
  try {
    m.storage = info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "";
    const std::string compression =
        info["compression_format"] ? info["compression_format"].as<std::string>() : "";
    if (!compression.empty()) {
      throw BagError(yaml, "compression_format '" + compression +
                               "': bags compressed by rosbag2 (file or message mode) are not "
                               "read; decompress them with `ros2 bag convert` first");
    }
    const YAML::Node files = info["relative_file_paths"];
    if (!files || !files.IsSequence() || files.size() == 0) {
      throw BagError(yaml, "'relative_file_paths' must list the bag's storage files");
    }
    for (const YAML::Node& f : files) m.files.emplace_back(f.as<std::string>());
    if (const YAML::Node topics = info["topics_with_message_count"]; topics) {
      if (!topics.IsSequence()) throw BagError(yaml, "'topics_with_message_count' is not a list");
      for (const YAML::Node& t : topics) {
        m.counts.emplace_back(t["topic_metadata"]["name"].as<std::string>(),
                              t["message_count"].as<std::uint64_t>());
      }
    }
  } catch (const YAML::Exception& e) {
    throw BagError(yaml, std::string("malformed rosbag2 metadata: ") + e.what());
  }
  return m;
}

}  // namespace

std::unique_ptr<BagStorage> open_storage(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw BagError(file, "cannot open for reading");
  std::array<char, 16> head{};
  in.read(head.data(), head.size());
  const auto n = static_cast<std::size_t>(in.gcount());
  if (n >= 8 && std::memcmp(head.data(), "\x89MCAP0\r\n", 8) == 0) return open_mcap_storage(file);
  if (n == 16 && std::memcmp(head.data(), "SQLite format 3", 16) == 0) {
    return open_sqlite_storage(file);
  }
  throw BagError(
      file, n == 0 ? "empty file, not a bag" : "neither an MCAP nor a SQLite3 file (wrong magic)");
}

Bag Bag::open(const fs::path& path) {
  Bag bag;
  bag.path_ = path;
  std::error_code ec;
  Metadata meta;
  fs::path meta_file;
  if (fs::is_directory(path, ec)) {
    meta_file = path / "metadata.yaml";
    if (!fs::exists(meta_file, ec)) {
      throw BagError(path,
                     "no metadata.yaml in the bag folder (name a .db3 or .mcap file to "
                     "read one without it)");
    }
    meta = read_metadata(meta_file);
    for (const fs::path& f : meta.files) {
      const fs::path full = path / f;
      if (!fs::exists(full, ec)) {
        throw BagError(meta_file, "lists '" + f.string() + "', which is not in " + path.string());
      }
      bag.files_.push_back(full);
    }
  } else if (fs::exists(path, ec)) {
    bag.files_.push_back(path);
    // A metadata.yaml beside the file gives the recorder's counts, if it lists the file.
    const fs::path beside = path.parent_path() / "metadata.yaml";
    if (fs::exists(beside, ec)) {
      try {
        Metadata m = read_metadata(beside);
        for (const fs::path& f : m.files) {
          if (f.filename() == path.filename()) meta = std::move(m);
        }
      } catch (const BagError&) {
        // Only the file was asked for: a bad metadata.yaml beside it is not its problem.
      }
    }
  } else {
    throw BagError(path, "no such bag folder or file");
  }

  for (const fs::path& f : bag.files_) {
    std::unique_ptr<BagStorage> s = open_storage(f);
    for (const TopicInfo& t : s->topics()) {
      auto it = std::find_if(bag.topics_.begin(), bag.topics_.end(),
                             [&](const TopicInfo& o) { return o.name == t.name; });
      if (it == bag.topics_.end()) {
        bag.topics_.push_back(t);
      } else {
        if (it->type != t.type) {
          throw BagError(f, "topic " + t.name + " is " + t.type + " here but " + it->type +
                                " in an earlier file");
        }
        it->count += t.count;
      }
    }
    bag.storages_.push_back(std::move(s));
  }
  if (bag.storage_.empty()) {
    bag.storage_ = meta.storage.empty()
                       ? (bag.files_.front().extension() == ".mcap" ? "mcap" : "sqlite3")
                       : meta.storage;
  }
  for (const auto& [name, count] : meta.counts) {
    for (TopicInfo& t : bag.topics_) {
      if (t.name == name) t.metadata_count = count;
    }
  }
  return bag;
}

std::optional<std::size_t> Bag::topic(const std::string& name) const {
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i].name == name) return i;
  }
  return std::nullopt;
}

void Bag::read(const std::function<void(const BagMessage&)>& fn,
               const std::vector<bool>& wanted) const {
  // Storage files name topics; the bag numbers them.
  std::vector<std::string> only;
  for (std::size_t i = 0; i < wanted.size() && i < topics_.size(); ++i) {
    if (wanted[i]) only.push_back(topics_[i].name);
  }
  if (!wanted.empty() && only.empty()) return;  // nothing wanted
  for (const auto& s : storages_) {
    std::string last_name;
    std::size_t last_index = 0;
    s->read(
        [&](const std::string& name, std::int64_t t, std::span<const std::byte> data) {
          if (name != last_name) {
            const std::optional<std::size_t> i = topic(name);
            if (!i) return;
            last_name = name;
            last_index = *i;
          }
          if (!wanted.empty() && (last_index >= wanted.size() || !wanted[last_index])) return;
          fn(BagMessage{last_index, t, data});
        },
        only);
  }
}

}  // namespace incline::eval::ros
