// MCAP storage, read against the MCAP specification (mcap.dev/spec):
//
//   magic, Header, data section records, [summary], [summary offsets], Footer, magic
//
// every record `opcode (u8) | content length (u64) | content`, little
// endian; strings u32-length-prefixed, byte arrays u32- or u64-prefixed, maps
// u32-byte-length-prefixed. Messages live at the top level or inside Chunk
// records (uncompressed, zstd or lz4 frames), next to the Schema and Channel
// records they refer to. The reader goes through the data section in order;
// the summary's Statistics, when written, give the counts without a pass.

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <fstream>
#include <map>

#include "incline/eval/rosbag.hpp"
#include "rosbag_storage.hpp"

namespace incline::eval::ros {
namespace {

namespace fs = std::filesystem;

constexpr std::array<unsigned char, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kStatistics = 0x0B,
  kDataEnd = 0x0F,
};

/// Bounds-checked little-endian reads over one record's content.
class Cursor {
 public:
  Cursor(std::span<const std::byte> bytes, const fs::path& file, const char* record)
      : bytes_(bytes), file_(file), record_(record) {}

  template <typename T>
  T get(const char* field) {
    T v{};
    std::memcpy(&v, take(sizeof(T), field), sizeof(T));
    return v;  // the machines this builds for are little endian (checked below)
  }
  std::string string(const char* field) {
    const auto n = get<std::uint32_t>(field);
    const std::byte* p = take(n, field);
    return {reinterpret_cast<const char*>(p), n};
  }
  std::span<const std::byte> bytes32(const char* field) {
    const auto n = get<std::uint32_t>(field);
    return {take(n, field), n};
  }
  std::span<const std::byte> bytes64(const char* field) {
    const auto n = get<std::uint64_t>(field);
    if (n > remaining()) fail(field, n);
    return {take(static_cast<std::size_t>(n), field), static_cast<std::size_t>(n)};
  }
  void skip_map(const char* field) {
    const auto n = get<std::uint32_t>(field);
    (void)take(n, field);
  }
  std::span<const std::byte> rest() {
    const std::span<const std::byte> r = bytes_.subspan(pos_);
    pos_ = bytes_.size();
    return r;
  }
  [[nodiscard]] std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  const std::byte* take(std::size_t n, const char* field) {
    if (n > remaining()) fail(field, n);
    const std::byte* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }
  [[noreturn]] void fail(const char* field, std::uint64_t n) const {
    throw BagError(file_, std::string(record_) + " record: field '" + field + "' needs " +
                              std::to_string(n) + " bytes, the record has " +
                              std::to_string(remaining()) + " left");
  }

  std::span<const std::byte> bytes_;
  std::size_t pos_{0};
  const fs::path& file_;
  const char* record_;
};

static_assert(std::endian::native == std::endian::little, "the MCAP reader assumes little endian");

struct Channel {
  std::string topic;
  std::uint16_t schema{0};
  std::string encoding;
};

/// Schema and channel tables, filled as their records come.
struct Tables {
  std::map<std::uint16_t, std::string> schemas;  ///< id -> name (the ROS type)
  std::map<std::uint16_t, Channel> channels;
};

void read_schema(std::span<const std::byte> content, const fs::path& file, Tables& t) {
  Cursor c(content, file, "Schema");
  const auto id = c.get<std::uint16_t>("id");
  t.schemas[id] = c.string("name");
}

void read_channel(std::span<const std::byte> content, const fs::path& file, Tables& t) {
  Cursor c(content, file, "Channel");
  const auto id = c.get<std::uint16_t>("id");
  Channel ch;
  ch.schema = c.get<std::uint16_t>("schema_id");
  ch.topic = c.string("topic");
  ch.encoding = c.string("message_encoding");
  c.skip_map("metadata");
  t.channels[id] = std::move(ch);
}

/// The records of a chunk, decompressed into `out`.
void decompress_chunk(const std::string& compression, std::span<const std::byte> in,
                      std::uint64_t size, std::vector<std::byte>& out, const fs::path& file,
                      std::uint64_t offset) {
  const std::string where = "chunk at offset " + std::to_string(offset);
  if (size > kMaxBagRecordBytes) {
    throw BagError(file, where + " declares " + std::to_string(size) +
                             " uncompressed bytes, more than the limit of " +
                             std::to_string(kMaxBagRecordBytes));
  }
  if (compression.empty()) {
    if (in.size() != size) {
      throw BagError(file, where + " is uncompressed with " + std::to_string(in.size()) +
                               " bytes but declares " + std::to_string(size));
    }
    out.assign(in.begin(), in.end());
    return;
  }
  out.resize(static_cast<std::size_t>(size));
  if (compression == "zstd") {
    const unsigned long long declared = ZSTD_getFrameContentSize(in.data(), in.size());
    if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != size) {
      throw BagError(file, where + ": its zstd frame holds " +
                               (declared == ZSTD_CONTENTSIZE_ERROR ? std::string("no valid frame")
                                                                   : std::to_string(declared)) +
                               " bytes, the chunk declares " + std::to_string(size));
    }
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n) != 0U || n != size) {
      throw BagError(file, where + ": zstd: " +
                               (ZSTD_isError(n) != 0U ? std::string(ZSTD_getErrorName(n))
                                                      : std::to_string(n) + " bytes, declared " +
                                                            std::to_string(size)));
    }
    return;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)) != 0U) {
      throw BagError(file, where + ": lz4: cannot create a decompression context");
    }
    std::size_t done_in = 0;
    std::size_t done_out = 0;
    std::size_t hint = 1;
    while (hint != 0 && done_in < in.size()) {
      std::size_t out_n = out.size() - done_out;
      std::size_t in_n = in.size() - done_in;
      hint =
          LZ4F_decompress(ctx, out.data() + done_out, &out_n, in.data() + done_in, &in_n, nullptr);
      if (LZ4F_isError(hint) != 0U) {
        LZ4F_freeDecompressionContext(ctx);
        throw BagError(file, where + ": lz4: " + LZ4F_getErrorName(hint));
      }
      done_in += in_n;
      done_out += out_n;
      if (in_n == 0 && out_n == 0) break;  // no progress: output full or input cut
    }
    LZ4F_freeDecompressionContext(ctx);
    if (hint != 0 || done_out != size) {
      throw BagError(file, where + ": lz4 frame gave " + std::to_string(done_out) +
                               " bytes (declared " + std::to_string(size) + ")" +
                               (hint != 0 ? ", and the frame is cut short" : ""));
    }
    return;
  }
  throw BagError(
      file, where + ": unknown compression '" + compression + "' (this reader knows zstd and lz4)");
}

class McapStorage final : public BagStorage {
 public:
  explicit McapStorage(fs::path file) : file_(std::move(file)) {
    std::error_code ec;
    size_ = fs::file_size(file_, ec);
    if (ec) throw BagError(file_, "cannot read: " + ec.message());
    // Magic, Header record head, Footer record (9 + 20), magic.
    constexpr std::uint64_t kSmallest = 8 + 9 + 29 + 8;
    std::ifstream in(file_, std::ios::binary);
    if (!in) throw BagError(file_, "cannot open for reading");
    std::array<unsigned char, 8> head{};
    in.read(reinterpret_cast<char*>(head.data()), 8);
    if (!in || head != kMagic) throw BagError(file_, "not an MCAP file (wrong magic)");
    if (size_ < kSmallest) {
      throw BagError(file_, "truncated: " + std::to_string(size_) +
                                " bytes, an MCAP file holds at least " + std::to_string(kSmallest));
    }
    std::array<unsigned char, 8> tail{};
    in.seekg(static_cast<std::streamoff>(size_ - 8));
    in.read(reinterpret_cast<char*>(tail.data()), 8);
    if (!in || tail != kMagic) {
      throw BagError(file_,
                     "truncated: no MCAP magic at its end (a recording cut short, or a partial "
                     "copy)");
    }
    // The footer: where the summary starts (0: none).
    std::array<std::byte, 29> footer{};
    in.seekg(static_cast<std::streamoff>(size_ - 8 - 29));
    in.read(reinterpret_cast<char*>(footer.data()), 29);
    if (!in || footer[0] != std::byte{kFooter}) {
      throw BagError(file_, "no Footer record before the closing magic");
    }
    std::uint64_t summary_start = 0;
    std::memcpy(&summary_start, footer.data() + 9, 8);
    data_end_ = size_ - 8 - 29;
    bool have_stats = false;
    if (summary_start != 0) {
      if (summary_start < 8 || summary_start > data_end_) {
        throw BagError(file_, "Footer's summary_start " + std::to_string(summary_start) +
                                  " lies outside the file");
      }
      have_stats = read_summary(in, summary_start);
      data_end_ = summary_start;
    }
    if (!have_stats) count_by_reading();
  }

  [[nodiscard]] std::vector<TopicInfo> topics() const override { return topics_; }
  [[nodiscard]] const fs::path& file() const override { return file_; }

  void read(
      const std::function<void(const std::string&, std::int64_t, std::span<const std::byte>)>& fn,
      const std::vector<std::string>& only) const override {
    // Every chunk is still decompressed (the message indexes could skip
    // those without a wanted channel; not done).
    Tables tables;
    scan(tables, [&](std::uint16_t channel, std::uint64_t log_time, std::span<const std::byte> d,
                     const Tables& t) {
      const auto it = t.channels.find(channel);
      if (it == t.channels.end()) {
        throw BagError(file_, "a message on channel " + std::to_string(channel) +
                                  ", which no Channel record before it defines");
      }
      if (!only.empty() && std::find(only.begin(), only.end(), it->second.topic) == only.end()) {
        return;
      }
      fn(it->second.topic, static_cast<std::int64_t>(log_time), d);
    });
  }

 private:
  using OnMessage =
      std::function<void(std::uint16_t, std::uint64_t, std::span<const std::byte>, const Tables&)>;

  /// Reads the record at the stream's position into `content`; its opcode.
  std::uint8_t next_record(std::ifstream& in, std::uint64_t& offset, std::uint64_t end,
                           std::vector<std::byte>& content) const {
    std::array<std::byte, 9> head{};
    if (end - offset < 9) {
      throw BagError(file_, "truncated: " + std::to_string(end - offset) +
                                " stray bytes at offset " + std::to_string(offset));
    }
    in.read(reinterpret_cast<char*>(head.data()), 9);
    std::uint64_t n = 0;
    std::memcpy(&n, head.data() + 1, 8);
    if (n > end - offset - 9 || n > kMaxBagRecordBytes) {
      throw BagError(file_, "record (opcode " + std::to_string(static_cast<unsigned>(head[0])) +
                                ") at offset " + std::to_string(offset) + " declares " +
                                std::to_string(n) + " bytes, the file has " +
                                std::to_string(end - offset - 9) + " left: truncated or corrupt");
    }
    content.resize(static_cast<std::size_t>(n));
    in.read(reinterpret_cast<char*>(content.data()), static_cast<std::streamsize>(n));
    if (!in) throw BagError(file_, "read failed at offset " + std::to_string(offset));
    offset += 9 + n;
    return static_cast<std::uint8_t>(head[0]);
  }

  /// Goes through the data section, calling `on_message` for each message.
  void scan(Tables& tables, const OnMessage& on_message) const {
    std::ifstream in(file_, std::ios::binary);
    if (!in) throw BagError(file_, "cannot open for reading");
    in.seekg(8);
    std::uint64_t offset = 8;
    std::vector<std::byte> content;
    std::vector<std::byte> chunk;
    bool first = true;
    while (offset < data_end_) {
      const std::uint64_t at = offset;
      const std::uint8_t op = next_record(in, offset, data_end_, content);
      if (first && op != kHeader) throw BagError(file_, "the first record is not a Header");
      first = false;
      if (op == kDataEnd || op == kFooter) break;
      if (op == kChunk) {
        Cursor c(content, file_, "Chunk");
        (void)c.get<std::uint64_t>("message_start_time");
        (void)c.get<std::uint64_t>("message_end_time");
        const auto size = c.get<std::uint64_t>("uncompressed_size");
        const auto crc = c.get<std::uint32_t>("uncompressed_crc");
        const std::string compression = c.string("compression");
        const std::span<const std::byte> records = c.bytes64("records");
        decompress_chunk(compression, records, size, chunk, file_, at);
        if (crc != 0) {
          const auto got = static_cast<std::uint32_t>(crc32(
              0L, reinterpret_cast<const Bytef*>(chunk.data()), static_cast<uInt>(chunk.size())));
          if (got != crc) {
            throw BagError(
                file_, "chunk at offset " + std::to_string(at) + ": CRC mismatch (corrupt data)");
          }
        }
        scan_records(chunk, tables, on_message, at);
      } else {
        handle(op, content, tables, on_message);
      }
    }
  }

  /// The records inside a decompressed chunk.
  void scan_records(std::span<const std::byte> records, Tables& tables, const OnMessage& on_message,
                    std::uint64_t chunk_at) const {
    std::size_t pos = 0;
    while (pos < records.size()) {
      if (records.size() - pos < 9) {
        throw BagError(
            file_, "chunk at offset " + std::to_string(chunk_at) + " ends inside a record header");
      }
      const auto op = static_cast<std::uint8_t>(records[pos]);
      std::uint64_t n = 0;
      std::memcpy(&n, records.data() + pos + 1, 8);
      if (n > records.size() - pos - 9) {
        throw BagError(file_, "chunk at offset " + std::to_string(chunk_at) +
                                  ": a record declares " + std::to_string(n) +
                                  " bytes past the chunk's end");
      }
      handle(op, records.subspan(pos + 9, static_cast<std::size_t>(n)), tables, on_message);
      pos += 9 + static_cast<std::size_t>(n);
    }
  }

  void handle(std::uint8_t op, std::span<const std::byte> content, Tables& tables,
              const OnMessage& on_message) const {
    if (op == kSchema) {
      read_schema(content, file_, tables);
    } else if (op == kChannel) {
      read_channel(content, file_, tables);
    } else if (op == kMessage) {
      Cursor c(content, file_, "Message");
      const auto channel = c.get<std::uint16_t>("channel_id");
      (void)c.get<std::uint32_t>("sequence");
      const auto log_time = c.get<std::uint64_t>("log_time");
      (void)c.get<std::uint64_t>("publish_time");
      on_message(channel, log_time, c.rest(), tables);
    }
    // Everything else (indexes, attachments, metadata) is not needed to read messages.
  }

  /// Topics from the summary's Schema, Channel and Statistics records; false
  /// when it has no Statistics (then the counts need a pass).
  bool read_summary(std::ifstream& in, std::uint64_t start) {
    in.clear();
    in.seekg(static_cast<std::streamoff>(start));
    std::uint64_t offset = start;
    std::vector<std::byte> content;
    Tables tables;
    std::map<std::uint16_t, std::uint64_t> counts;
    bool stats = false;
    while (offset < data_end_) {
      const std::uint8_t op = next_record(in, offset, data_end_, content);
      if (op == kSchema) read_schema(content, file_, tables);
      if (op == kChannel) read_channel(content, file_, tables);
      if (op == kStatistics) {
        Cursor c(content, file_, "Statistics");
        (void)c.get<std::uint64_t>("message_count");
        (void)c.get<std::uint16_t>("schema_count");
        (void)c.get<std::uint32_t>("channel_count");
        (void)c.get<std::uint32_t>("attachment_count");
        (void)c.get<std::uint32_t>("metadata_count");
        (void)c.get<std::uint32_t>("chunk_count");
        (void)c.get<std::uint64_t>("message_start_time");
        (void)c.get<std::uint64_t>("message_end_time");
        const auto bytes = c.get<std::uint32_t>("channel_message_counts");
        if (bytes > c.remaining() || bytes % 10 != 0) {
          throw BagError(file_, "Statistics record: channel_message_counts of " +
                                    std::to_string(bytes) + " bytes is malformed");
        }
        for (std::uint32_t i = 0; i < bytes / 10; ++i) {
          const auto ch = c.get<std::uint16_t>("channel_message_counts");
          counts[ch] = c.get<std::uint64_t>("channel_message_counts");
        }
        stats = true;
      }
    }
    if (!stats) return false;
    for (const auto& [id, ch] : tables.channels) add_topic(ch, tables, counts[id]);
    return true;
  }

  void count_by_reading() {
    Tables tables;
    std::map<std::uint16_t, std::uint64_t> counts;
    scan(tables, [&](std::uint16_t channel, std::uint64_t, std::span<const std::byte>,
                     const Tables&) { ++counts[channel]; });
    topics_.clear();
    for (const auto& [id, ch] : tables.channels) add_topic(ch, tables, counts[id]);
  }

  /// Channels of one topic (several publishers) are one topic.
  void add_topic(const Channel& ch, const Tables& tables, std::uint64_t count) {
    for (TopicInfo& t : topics_) {
      if (t.name == ch.topic) {
        t.count += count;
        return;
      }
    }
    TopicInfo t;
    t.name = ch.topic;
    const auto s = tables.schemas.find(ch.schema);
    t.type = s == tables.schemas.end() ? std::string() : s->second;
    t.serialization_format = ch.encoding;
    t.count = count;
    topics_.push_back(std::move(t));
  }

  fs::path file_;
  std::uint64_t size_{0};
  std::uint64_t data_end_{0};  ///< where the data section's records end (summary or footer)
  std::vector<TopicInfo> topics_;
};

}  // namespace

std::unique_ptr<BagStorage> open_mcap_storage(const fs::path& file) {
  return std::make_unique<McapStorage>(file);
}

}  // namespace incline::eval::ros
