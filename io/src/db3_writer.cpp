// rosbag2 sqlite3 writer: FOLDER/metadata.yaml and FOLDER/<folder name>_0.db3 with the tables of rosbag2's
// schema version 4 (ROS 2 Iron and later: topics with type_description_hash, message_definitions), so that
// `ros2 bag info` and liuw read it. Messages go in one transaction; the timestamp index exists from the start.
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "message_sink.hpp"

namespace liuw::io::detail {
namespace {

namespace fs = std::filesystem;

class Db3Sink : public MessageSink {
 public:
  explicit Db3Sink(const std::string& folder) : folder_(folder) {
    std::error_code ec;
    const fs::path dir(folder);
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
      throw BagWriteError("db3 writer: " + folder + " exists and is not a folder");
    }
    fs::create_directories(dir, ec);
    if (ec) throw BagWriteError("db3 writer: cannot create folder " + folder + ": " + ec.message());
    name_ = dir.filename().string();
    if (name_.empty()) name_ = dir.parent_path().filename().string();
    db_path_ = (dir / (name_ + "_0.db3")).string();
    // Overwrite: the previous database and metadata of the same name go first.
    fs::remove(db_path_, ec);
    fs::remove(db_path_ + "-journal", ec);
    fs::remove(dir / "metadata.yaml", ec);
    if (sqlite3_open_v2(db_path_.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
      const std::string err = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw BagWriteError("db3 writer: cannot create " + db_path_ + ": " + err);
    }
    exec(
        "PRAGMA journal_mode=OFF; PRAGMA synchronous=OFF;"
        "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);"
        "INSERT INTO schema VALUES(4,'liuw');"
        "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);"
        "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,serialization_format TEXT "
        "NOT NULL,offered_qos_profiles TEXT NOT NULL,type_description_hash TEXT NOT NULL);"
        "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,encoding TEXT NOT NULL,"
        "encoded_message_definition TEXT NOT NULL,type_description_hash TEXT NOT NULL);"
        "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB "
        "NOT NULL);"
        "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
        "BEGIN;");
    prepare(&insert_, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?, ?, ?)");
  }
  ~Db3Sink() override {
    sqlite3_finalize(insert_);
    sqlite3_close(db_);
  }

  int add_topic(const std::string& topic, const std::string& type, const std::string& definition) override {
    const int id = static_cast<int>(topics_.size() + 1);
    topics_.push_back({topic, type, 0});
    sqlite3_stmt* s = nullptr;
    prepare(&s, "INSERT INTO topics VALUES(?, ?, ?, 'cdr', '', '')");
    sqlite3_bind_int(s, 1, id);
    sqlite3_bind_text(s, 2, topic.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(s, 3, type.c_str(), -1, SQLITE_TRANSIENT);
    step_and_finalize(s, "topics");
    if (!defined_.count(type)) {
      defined_[type] = true;
      prepare(&s,
              "INSERT INTO message_definitions(topic_type, encoding, encoded_message_definition, "
              "type_description_hash) VALUES(?, 'ros2msg', ?, '')");
      sqlite3_bind_text(s, 1, type.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(s, 2, definition.c_str(), -1, SQLITE_TRANSIENT);
      step_and_finalize(s, "message_definitions");
    }
    return id;
  }

  void write(int topic, uint64_t ns, const uint8_t* data, size_t size) override {
    sqlite3_bind_int(insert_, 1, topic);
    sqlite3_bind_int64(insert_, 2, static_cast<sqlite3_int64>(ns));
    sqlite3_bind_blob64(insert_, 3, data, size, SQLITE_STATIC);
    if (sqlite3_step(insert_) != SQLITE_DONE) fail("writing a message");
    sqlite3_reset(insert_);
    ++topics_[static_cast<size_t>(topic - 1)].count;
    if (messages_ == 0) t_first_ = ns;
    t_first_ = std::min(t_first_, ns);
    t_last_ = std::max(t_last_, ns);
    ++messages_;
  }

  void close() override {
    if (!db_) return;
    const std::string meta = metadata_yaml();
    sqlite3_stmt* s = nullptr;
    prepare(&s, "INSERT INTO metadata(metadata_version, metadata) VALUES(5, ?)");
    sqlite3_bind_text(s, 1, meta.c_str(), -1, SQLITE_TRANSIENT);
    step_and_finalize(s, "metadata");
    exec("COMMIT;");
    sqlite3_finalize(insert_);
    insert_ = nullptr;
    if (sqlite3_close(db_) != SQLITE_OK) fail("closing");
    db_ = nullptr;
    std::ofstream out(fs::path(folder_) / "metadata.yaml");
    out << meta;
    if (!out) throw BagWriteError("db3 writer: cannot write " + (fs::path(folder_) / "metadata.yaml").string());
  }

 private:
  struct Topic {
    std::string name, type;
    uint64_t count;
  };

  [[noreturn]] void fail(const std::string& what) const {
    throw BagWriteError("db3 writer: " + what + " in " + db_path_ + " failed: " + sqlite3_errmsg(db_));
  }
  void exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string e = err ? err : "?";
      sqlite3_free(err);
      throw BagWriteError("db3 writer: " + db_path_ + ": " + e);
    }
  }
  void prepare(sqlite3_stmt** s, const char* sql) {
    if (sqlite3_prepare_v2(db_, sql, -1, s, nullptr) != SQLITE_OK) fail("preparing a statement");
  }
  void step_and_finalize(sqlite3_stmt* s, const char* table) {
    const int rc = sqlite3_step(s);
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE) fail(std::string("writing the ") + table + " table");
  }

  std::string metadata_yaml() const {
    const uint64_t duration = messages_ ? t_last_ - t_first_ : 0;
    std::string y = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n";
    y += "  duration:\n    nanoseconds: " + std::to_string(duration) + "\n";
    y += "  starting_time:\n    nanoseconds_since_epoch: " + std::to_string(t_first_) + "\n";
    y += "  message_count: " + std::to_string(messages_) + "\n  topics_with_message_count:\n";
    for (const Topic& t : topics_) {
      y += "    - topic_metadata:\n        name: " + t.name + "\n        type: " + t.type +
           "\n        serialization_format: cdr\n        offered_qos_profiles: \"\"\n      message_count: " +
           std::to_string(t.count) + "\n";
    }
    const std::string file = name_ + "_0.db3";
    y += "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - " + file + "\n";
    y += "  files:\n    - path: " + file +
         "\n      starting_time:\n        nanoseconds_since_epoch: " + std::to_string(t_first_) +
         "\n      duration:\n        nanoseconds: " + std::to_string(duration) +
         "\n      message_count: " + std::to_string(messages_) + "\n";
    return y;
  }

  std::string folder_, name_, db_path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  std::vector<Topic> topics_;
  std::map<std::string, bool> defined_;
  uint64_t messages_ = 0, t_first_ = 0, t_last_ = 0;
};

}  // namespace

std::unique_ptr<MessageSink> open_db3_sink(const std::string& folder) {
  return std::make_unique<Db3Sink>(folder);
}

}  // namespace liuw::io::detail
