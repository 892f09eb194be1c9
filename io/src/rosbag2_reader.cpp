// rosbag2 bags without ROS 2: a folder with metadata.yaml and its storage files (sqlite3 .db3, or .mcap, which
// the MCAP reader reads), or one .db3 file. The .db3 is read with libsqlite3: topics(id, name, type,
// serialization_format, ...), messages(id, topic_id, timestamp, data) in timestamp order, and, from ROS 2 Iron on,
// message_definitions(topic_type, encoding, encoded_message_definition). A time window is a range query on the
// timestamp index (rosbag2 creates it; without it SQLite scans the table). Messages compressed one by one
// (compression_mode MESSAGE, zstd) are decompressed; whole-file compression is refused with a hint.
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>

#include "container.hpp"

namespace liuw::io::detail {
namespace {

namespace fs = std::filesystem;

double ns_to_sec(int64_t ns) {
  if (ns < 0) return static_cast<double>(ns) * 1e-9;
  const auto u = static_cast<uint64_t>(ns);
  return static_cast<double>(u / 1000000000ull) + 1e-9 * static_cast<double>(u % 1000000000ull);
}

/// Seconds -> nanoseconds, clamped to int64 (a window's infinite ends included).
int64_t sec_to_ns(double s) {
  if (!(s > -9.2e9)) return INT64_MIN;
  if (!(s < 9.2e9)) return INT64_MAX;
  return static_cast<int64_t>(std::floor(s * 1e9));
}

/// What metadata.yaml says (the parts liuw uses).
struct Metadata {
  std::string path;
  int version = 0;
  std::string storage;  ///< "sqlite3" or "mcap"
  std::vector<std::string> files;
  std::string compression_format, compression_mode;
  std::map<std::string, std::string> serialization;  ///< topic -> serialization_format
  std::map<std::string, size_t> counts;              ///< topic -> message_count
};

Metadata read_metadata(const std::string& path) {
  Metadata m;
  m.path = path;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw BagError(path + ": not readable YAML (" + e.what() + ")");
  }
  const YAML::Node info = root.IsMap() ? root["rosbag2_bagfile_information"] : YAML::Node();
  if (!info || !info.IsMap()) throw BagError(path + ": no rosbag2_bagfile_information: not a rosbag2 metadata.yaml");
  try {
    if (info["version"]) m.version = info["version"].as<int>();
    if (info["storage_identifier"]) m.storage = info["storage_identifier"].as<std::string>();
    if (info["compression_format"]) m.compression_format = info["compression_format"].as<std::string>();
    if (info["compression_mode"]) m.compression_mode = info["compression_mode"].as<std::string>();
    if (info["relative_file_paths"]) {
      for (const auto& f : info["relative_file_paths"]) m.files.push_back(f.as<std::string>());
    }
    if (info["topics_with_message_count"]) {
      for (const auto& t : info["topics_with_message_count"]) {
        if (!t.IsMap()) continue;
        const YAML::Node tm = t["topic_metadata"];
        if (tm && !tm.IsMap()) continue;
        if (!tm || !tm["name"]) continue;
        const std::string name = tm["name"].as<std::string>();
        if (tm["serialization_format"]) m.serialization[name] = tm["serialization_format"].as<std::string>();
        if (t["message_count"]) m.counts[name] = t["message_count"].as<size_t>();
      }
    }
  } catch (const YAML::Exception& e) {
    throw BagError(path + ":" + std::to_string(e.mark.line + 1) + ": unexpected value in rosbag2 metadata (" + e.msg +
                   ")");
  }
  if (m.storage.empty()) throw BagError(path + ": rosbag2_bagfile_information.storage_identifier is missing");
  if (m.storage != "sqlite3" && m.storage != "mcap") {
    throw BagError(path + ": storage_identifier '" + m.storage + "' is not one liuw reads (sqlite3 or mcap)");
  }
  if (m.files.empty()) throw BagError(path + ": rosbag2_bagfile_information.relative_file_paths lists no file");
  if (!m.compression_format.empty() && m.compression_mode == "FILE") {
    throw BagError(path + ": the bag's files are compressed as a whole (" + m.compression_format +
                   ", compression_mode FILE): decompress them first (ros2 bag convert, or zstd -d on each file "
                   "and edit metadata.yaml), then run liuw on the result");
  }
  if (!m.compression_format.empty() && m.compression_format != "zstd") {
    throw BagError(path + ": compression_format '" + m.compression_format + "' is not one liuw reads (zstd)");
  }
  return m;
}

/// `path` as an SQLite URI (percent-encoding what a URI path cannot hold).
std::string sqlite_uri(const std::string& path, bool immutable) {
  std::string out = "file:";
  for (const char ch : fs::absolute(path).string()) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '%' || c == '?' || c == '#' || c < 0x20 || c >= 0x7f) {
      const char* d = "0123456789ABCDEF";
      out += '%';
      out += d[c >> 4];
      out += d[c & 15];
    } else {
      out += ch;
    }
  }
  return out + (immutable ? "?mode=ro&immutable=1" : "?mode=ro");
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path) : path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      const std::string err = sqlite3_errmsg(db);
      throw BagError(path + ": " +
                     (err.find("not a database") != std::string::npos
                          ? "not an SQLite database (" + err + ")"
                          : "cannot query the rosbag2 database (" + err + ")"));
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  /// True while there is a row; a corrupt database is a BagError naming `where`.
  bool step(const std::string& where) {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw BagError(path_ + ": reading " + where + " failed (" + sqlite3_errmsg(sqlite3_db_handle(stmt_)) +
                   "): the database is truncated or corrupt");
  }
  sqlite3_stmt* get() const { return stmt_; }
  std::string text(int col) const {
    const auto* t = sqlite3_column_text(stmt_, col);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  }

 private:
  std::string path_;
  sqlite3_stmt* stmt_ = nullptr;
};

class Db3Container : public Container {
 public:
  /// `meta` may be null (a .db3 file without metadata.yaml beside it).
  Db3Container(const std::string& path, const Metadata* meta) : path_(path) {
    info_.path = path;
    info_.format = "rosbag2 sqlite3";
    std::error_code ec;
    if (!fs::exists(path, ec)) throw BagError(path + ": no such file");
    if (fs::file_size(path, ec) == 0 && !ec) throw BagError(path + ": empty file (0 bytes), not a rosbag2 database");
    if (meta) {
      metadata_ = *meta;
      have_metadata_ = true;
    }
    const bool wal = fs::exists(path + "-wal", ec);
    if (sqlite3_open_v2(sqlite_uri(path, !wal).c_str(), &db_,
                        SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
      const std::string err = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw BagError(path + ": cannot open the database (" + err + ")");
    }
    sqlite3_exec(db_, "PRAGMA mmap_size=2147418112;", nullptr, nullptr, nullptr);
    try {
      load();
    } catch (...) {
      sqlite3_close(db_);
      db_ = nullptr;
      throw;
    }
  }
  ~Db3Container() override {
    if (zstd_) ZSTD_freeDCtx(zstd_);
    sqlite3_close(db_);
  }

  void read(const std::vector<std::string>& topics, const TimeWindow& window,
            const std::function<void(const RawMessage&)>& fn) override {
    std::string ids;
    for (const auto& kv : topic_of_id_) {
      const TopicInfo& t = info_.topics[kv.second];
      if (!topics.empty() && std::find(topics.begin(), topics.end(), t.name) == topics.end()) continue;
      ids += (ids.empty() ? "" : ",") + std::to_string(kv.first);
    }
    if (ids.empty()) return;
    // The timestamp index (rosbag2 creates it) gives time order and the window's range; ties keep the order of
    // recording (id).
    const std::string range = window.bounded()
                                  ? " AND timestamp BETWEEN " + std::to_string(sec_to_ns(window.from - kSeekMargin)) +
                                        " AND " + std::to_string(sec_to_ns(window.to + kSeekMargin))
                                  : "";
    Statement q(db_,
                "SELECT id, topic_id, timestamp, data FROM messages WHERE topic_id IN (" + ids + ")" + range +
                    " ORDER BY timestamp, id",
                path_);
    int64_t last_id = 0;
    double last_t = 0.0;
    std::vector<uint8_t> buffer;
    size_t delivered = 0;
    try {
      while (q.step("the messages table after row id " + std::to_string(last_id))) {
        sqlite3_stmt* s = q.get();
        last_id = sqlite3_column_int64(s, 0);
        const auto it = topic_of_id_.find(sqlite3_column_int64(s, 1));
        if (it == topic_of_id_.end()) continue;
        RawMessage m;
        m.topic = &info_.topics[it->second];
        m.t = ns_to_sec(sqlite3_column_int64(s, 2));
        if (!window.contains(m.t)) continue;
        m.data = static_cast<const uint8_t*>(sqlite3_column_blob(s, 3));
        m.size = static_cast<size_t>(sqlite3_column_bytes(s, 3));
        m.wire = Wire::kCdr;
        m.where_a = static_cast<uint64_t>(last_id);
        if (message_compressed_ && !decompress(m, buffer)) continue;
        last_t = m.t;
        ++delivered;
        fn(m);
      }
    } catch (const BagError& e) {
      throw BagError(std::string(e.what()) + "; read " + std::to_string(delivered) +
                     " messages up to t=" + fmt_time(last_t));
    }
  }

  std::string describe(const RawMessage& m) const override {
    return "messages row id " + std::to_string(m.where_a) + " of " + fs::path(path_).filename().string();
  }

 private:
  [[noreturn]] void fail(const std::string& why) const { throw BagError(path_ + ": " + why); }

  bool has_table(const std::string& name) {
    Statement q(db_, "SELECT name FROM sqlite_master WHERE type='table' AND name='" + name + "'", path_);
    return q.step("the table list");
  }

  void load() {
    if (!has_table("messages") || !has_table("topics")) {
      fail("an SQLite database without the tables topics and messages: not a rosbag2 bag");
    }
    std::string distro;
    if (has_table("schema")) {
      Statement q(db_, "SELECT schema_version, ros_distro FROM schema", path_);
      if (q.step("the schema table")) distro = "schema version " + q.text(0) + ", ros_distro " + q.text(1);
    }
    std::map<std::string, std::string> definitions;  // type -> ros2msg text
    if (has_table("message_definitions")) {
      Statement q(db_, "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions", path_);
      while (q.step("the message_definitions table")) {
        if (q.text(1) == "ros2msg") definitions[q.text(0)] = q.text(2);
      }
    }
    std::map<int64_t, TopicInfo> by_id;
    {
      Statement q(db_, "SELECT id, name, type, serialization_format FROM topics", path_);
      while (q.step("the topics table")) {
        TopicInfo t;
        t.name = q.text(1);
        t.type = q.text(2);
        t.encoding = q.text(3);
        if (t.encoding.empty() && have_metadata_) {
          const auto it = metadata_.serialization.find(t.name);
          if (it != metadata_.serialization.end()) t.encoding = it->second;
        }
        if (t.encoding.empty()) {
          t.encoding = "cdr";
          note("topic " + t.name + " gives no serialization_format; read as cdr (the only one ROS 2 records)");
        }
        const auto d = definitions.find(t.type);
        if (d != definitions.end()) t.definition = d->second;
        by_id[sqlite3_column_int64(q.get(), 0)] = t;
      }
    }
    {
      Statement q(db_, "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id",
                  path_);
      while (q.step("the messages table")) {
        const auto it = by_id.find(sqlite3_column_int64(q.get(), 0));
        if (it == by_id.end()) {
          note("messages of topic id " + q.text(0) + ", which the topics table does not list, are skipped");
          continue;
        }
        it->second.count = static_cast<size_t>(sqlite3_column_int64(q.get(), 1));
        it->second.t_begin = ns_to_sec(sqlite3_column_int64(q.get(), 2));
        it->second.t_end = ns_to_sec(sqlite3_column_int64(q.get(), 3));
      }
    }
    std::vector<std::pair<int64_t, TopicInfo>> sorted(by_id.begin(), by_id.end());
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
      return a.second.name != b.second.name ? a.second.name < b.second.name : a.first < b.first;
    });
    bool first = true;
    for (auto& kv : sorted) {
      const TopicInfo& t = kv.second;
      if (t.encoding != "cdr") note("topic " + t.name + " is serialised as '" + t.encoding + "' (liuw decodes cdr)");
      if (t.count > 0) {
        info_.t_begin = first ? t.t_begin : std::min(info_.t_begin, t.t_begin);
        info_.t_end = first ? t.t_end : std::max(info_.t_end, t.t_end);
        first = false;
      }
      if (have_metadata_) {
        const auto mc = metadata_.counts.find(t.name);
        if (mc != metadata_.counts.end() && metadata_.files.size() == 1 && mc->second != t.count) {
          note("metadata.yaml counts " + std::to_string(mc->second) + " messages on " + t.name + ", the database " +
               std::to_string(t.count));
        }
      }
      topic_of_id_[kv.first] = info_.topics.size();
      info_.topics.push_back(t);
    }
    message_compressed_ =
        have_metadata_ && metadata_.compression_mode == "MESSAGE" && !metadata_.compression_format.empty();
    info_.details =
        (distro.empty() ? std::string("no schema table (written before ROS 2 Foxy's schema version 2)") : distro) +
        (definitions.empty() ? "; no message definitions stored (types are known by name only)"
                             : "; message definitions stored for " + std::to_string(definitions.size()) + " types") +
        (have_metadata_ ? "; metadata.yaml version " + std::to_string(metadata_.version)
                        : "; no metadata.yaml beside it") +
        (message_compressed_ ? "; messages zstd-compressed one by one" : "");
  }

  bool decompress(RawMessage& m, std::vector<uint8_t>& buffer) {
    const unsigned long long n = ZSTD_getFrameContentSize(m.data, m.size);
    if (n == ZSTD_CONTENTSIZE_ERROR || n == ZSTD_CONTENTSIZE_UNKNOWN || n > (1ull << 30)) {
      note(describe(m) + ": not a zstd frame with a known size; skipped");
      return false;
    }
    if (!zstd_) zstd_ = ZSTD_createDCtx();
    buffer.resize(static_cast<size_t>(n));
    const size_t r = ZSTD_decompressDCtx(zstd_, buffer.data(), buffer.size(), m.data, m.size);
    if (ZSTD_isError(r) || r != n) {
      note(describe(m) + ": does not decompress (" + std::string(ZSTD_isError(r) ? ZSTD_getErrorName(r) : "short") +
           "); skipped");
      return false;
    }
    m.data = buffer.data();
    m.size = buffer.size();
    return true;
  }

  std::string path_;
  sqlite3* db_ = nullptr;
  Metadata metadata_;
  bool have_metadata_ = false;
  bool message_compressed_ = false;
  std::map<int64_t, size_t> topic_of_id_;  ///< topics.id -> index into info_.topics
  ZSTD_DCtx* zstd_ = nullptr;
};

/// The files of a split bag, one after the other (rosbag2 splits by size or duration, in time order).
class ChainContainer : public Container {
 public:
  ChainContainer(std::vector<std::unique_ptr<Container>> parts, const std::string& path, const std::string& format)
      : parts_(std::move(parts)) {
    info_.path = path;
    info_.format = format;
    std::map<std::pair<std::string, std::string>, TopicInfo> merged;
    bool first = true;
    for (const auto& p : parts_) {
      const SourceInfo& in = p->info();
      for (const TopicInfo& t : in.topics) {
        TopicInfo& m = merged[{t.name, t.type}];
        if (m.name.empty()) {
          m = t;
          continue;
        }
        if (t.count > 0) {
          m.t_begin = m.count > 0 ? std::min(m.t_begin, t.t_begin) : t.t_begin;
          m.t_end = std::max(m.t_end, t.t_end);
        }
        m.count += t.count;
        if (m.definition.empty()) m.definition = t.definition;
      }
      if (!in.topics.empty()) {
        info_.t_begin = first ? in.t_begin : std::min(info_.t_begin, in.t_begin);
        info_.t_end = first ? in.t_end : std::max(info_.t_end, in.t_end);
        first = false;
      }
      info_.indexed = info_.indexed && in.indexed;
      if (in.truncated) {
        info_.truncated = true;
        info_.truncation = in.path + ": " + in.truncation;
      }
      for (const std::string& n : in.notes) info_.notes.push_back(in.path + ": " + n);
    }
    for (auto& kv : merged) info_.topics.push_back(kv.second);
    info_.details = std::to_string(parts_.size()) + " files; first: " + parts_.front()->info().details;
  }

  void read(const std::vector<std::string>& topics, const TimeWindow& window,
            const std::function<void(const RawMessage&)>& fn) override {
    for (size_t i = 0; i < parts_.size(); ++i) {
      const SourceInfo& in = parts_[i]->info();
      if (window.bounded() && !in.topics.empty() && (in.t_end < window.from || in.t_begin > window.to)) continue;
      parts_[i]->on_warning = on_warning;
      parts_[i]->read(topics, window, [&](const RawMessage& m) {
        RawMessage out = m;
        out.file = static_cast<int>(i);
        out.topic = mine(*m.topic);
        fn(out);
      });
    }
  }

  std::string describe(const RawMessage& m) const override { return parts_[static_cast<size_t>(m.file)]->describe(m); }

 private:
  const TopicInfo* mine(const TopicInfo& t) const {
    for (const TopicInfo& m : info_.topics) {
      if (m.name == t.name && m.type == t.type) return &m;
    }
    return &t;
  }
  std::vector<std::unique_ptr<Container>> parts_;
};

/// Wraps the container of a single-file folder so that it reports the folder as its path and format.
std::unique_ptr<Container> folder_parts(const Metadata& meta, const fs::path& folder) {
  std::vector<std::unique_ptr<Container>> parts;
  for (const std::string& f : meta.files) {
    const fs::path file = folder / f;
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      throw BagError(meta.path + ": relative_file_paths lists " + f + ", which is not in " + folder.string());
    }
    if (meta.storage == "mcap") {
      parts.push_back(open_mcap(file.string()));
    } else {
      parts.push_back(std::make_unique<Db3Container>(file.string(), &meta));
    }
  }
  if (parts.size() == 1) return std::move(parts.front());
  return std::make_unique<ChainContainer>(std::move(parts), folder.string(),
                                          meta.storage == "mcap" ? "rosbag2 MCAP" : "rosbag2 sqlite3");
}

}  // namespace

std::unique_ptr<Container> open_rosbag2(const std::string& path) {
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_directory(p, ec)) {
    const fs::path meta = p / "metadata.yaml";
    if (!fs::exists(meta, ec)) {
      bool has_db3 = false;
      for (const auto& e : fs::directory_iterator(p, ec)) has_db3 = has_db3 || e.path().extension() == ".db3";
      throw BagError(path + ": a folder without metadata.yaml, so not a rosbag2 bag" +
                     std::string(has_db3 ? " (it holds .db3 files: pass one of them, or recreate metadata.yaml "
                                           "with `ros2 bag reindex`)"
                                         : ""));
    }
    return folder_parts(read_metadata(meta.string()), p);
  }
  // A .db3 file: its folder's metadata.yaml is used when it lists this file.
  const fs::path meta = p.parent_path() / "metadata.yaml";
  if (fs::exists(meta, ec)) {
    Metadata m = read_metadata(meta.string());
    if (std::find(m.files.begin(), m.files.end(), p.filename().string()) != m.files.end()) {
      return std::make_unique<Db3Container>(path, &m);
    }
  }
  return std::make_unique<Db3Container>(path, nullptr);
}

}  // namespace liuw::io::detail
