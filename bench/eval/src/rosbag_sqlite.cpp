// rosbag2's SQLite3 storage: tables `topics` (id, name, type,
// serialization_format, ...) and `messages` (id, topic_id, timestamp, data).

#include <sqlite3.h>

#include <algorithm>
#include <map>
#include <memory>

#include "incline/eval/rosbag.hpp"
#include "rosbag_storage.hpp"

namespace incline::eval::ros {
namespace {

namespace fs = std::filesystem;

/// A URI for `file` with the characters SQLite's URI parser treats
/// specially escaped.
std::string file_uri(const fs::path& file) {
  std::string uri = "file:";
  for (const char c : fs::absolute(file).string()) {
    if (c == '%' || c == '?' || c == '#') {
      static constexpr char kHex[] = "0123456789ABCDEF";
      const auto u = static_cast<unsigned char>(c);
      uri += '%';
      uri += kHex[u >> 4];
      uri += kHex[u & 15];
    } else {
      uri += c;
    }
  }
  // Read-only and immutable: no lock, no -wal/-shm files beside the bag.
  return uri + "?mode=ro&immutable=1";
}

class Statement {
 public:
  Statement(sqlite3* db, const char* sql, const fs::path& file) : file_(file) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      throw BagError(file, std::string("not a rosbag2 SQLite bag (") + sqlite3_errmsg(db) + ")");
    }
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement() { sqlite3_finalize(stmt_); }
  /// The next row; false at the end. Throws BagError for a corrupt file.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw BagError(file_, std::string("cannot read the SQLite database (") + sqlite3_errstr(rc) +
                              "): truncated or corrupt");
  }
  [[nodiscard]] std::int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }
  [[nodiscard]] std::string text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
  }
  [[nodiscard]] std::span<const std::byte> blob(int col) const {
    const void* p = sqlite3_column_blob(stmt_, col);
    const int n = sqlite3_column_bytes(stmt_, col);
    if (p == nullptr || n <= 0) return {};
    return {static_cast<const std::byte*>(p), static_cast<std::size_t>(n)};
  }

 private:
  sqlite3_stmt* stmt_{nullptr};
  const fs::path& file_;
};

class SqliteStorage final : public BagStorage {
 public:
  explicit SqliteStorage(fs::path file) : file_(std::move(file)) {
    const std::string uri = file_uri(file_);
    sqlite3* db = nullptr;
    const int rc =
        sqlite3_open_v2(uri.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    db_.reset(db);  // even a failed open gives a handle to close
    if (rc != SQLITE_OK) {
      throw BagError(file_, std::string("cannot open as SQLite (") +
                                (db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc)) + ")");
    }
    // The topics, checked before any message is read.
    Statement s(db_.get(), "SELECT id, name, type, serialization_format FROM topics ORDER BY id",
                file_);
    while (s.step()) {
      TopicInfo t;
      t.name = s.text(1);
      t.type = s.text(2);
      t.serialization_format = s.text(3);
      ids_[s.integer(0)] = topics_.size();
      topics_.push_back(std::move(t));
    }
    Statement c(db_.get(), "SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id", file_);
    while (c.step()) {
      const auto it = ids_.find(c.integer(0));
      if (it == ids_.end()) {
        throw BagError(file_, "messages of topic id " + std::to_string(c.integer(0)) +
                                  ", which the topics table does not list");
      }
      topics_[it->second].count = static_cast<std::uint64_t>(c.integer(1));
    }
  }
  SqliteStorage(const SqliteStorage&) = delete;
  SqliteStorage& operator=(const SqliteStorage&) = delete;
  ~SqliteStorage() override = default;

  [[nodiscard]] std::vector<TopicInfo> topics() const override { return topics_; }
  [[nodiscard]] const fs::path& file() const override { return file_; }

  void read(
      const std::function<void(const std::string&, std::int64_t, std::span<const std::byte>)>& fn,
      const std::vector<std::string>& only) const override {
    // The wanted topics' ids in the query (numbers of our own: no quoting).
    std::string wanted;
    for (const auto& [id, index] : ids_) {
      if (!only.empty() && std::find(only.begin(), only.end(), topics_[index].name) == only.end()) {
        continue;
      }
      if (!wanted.empty()) wanted += ',';
      wanted += std::to_string(id);
    }
    if (wanted.empty()) return;
    const std::string sql = "SELECT topic_id, timestamp, data FROM messages WHERE topic_id IN (" +
                            wanted + ") ORDER BY timestamp, id";
    Statement s(db_.get(), sql.c_str(), file_);
    while (s.step()) {
      const auto it = ids_.find(s.integer(0));
      if (it == ids_.end()) continue;  // refused when counting: cannot happen
      fn(topics_[it->second].name, s.integer(1), s.blob(2));
    }
  }

 private:
  fs::path file_;
  /// Closed when the storage goes, or when its constructor throws (a
  /// member's destructor runs then; the class's own would not).
  struct Close {
    void operator()(sqlite3* db) const { sqlite3_close(db); }
  };
  std::unique_ptr<sqlite3, Close> db_;
  std::vector<TopicInfo> topics_;
  std::map<std::int64_t, std::size_t> ids_;  ///< topics.id -> index in topics_
};

}  // namespace

std::unique_ptr<BagStorage> open_sqlite_storage(const fs::path& file) {
  return std::make_unique<SqliteStorage>(file);
}

}  // namespace incline::eval::ros
