// Result files: TUM trajectory, CSV log (one flushed row at a time, so a crash loses nothing), binary PCD map,
// and the small readers the tests and the evaluator use to read them back. PCL is not used: a PCD file of
// x y z float32 is a ten-line header and a block of floats.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace liuw::io {

/// Cannot create, write or parse a result file; the message names the file (and line for readers).
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One line of a TUM trajectory: the pose T_G_I at time t.
struct TumPose {
  double t = 0.0;
  Eigen::Vector3d p_G_I = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_G_I = Eigen::Quaterniond::Identity();
};

/// Writes "t x y z qx qy qz qw" lines (time %.9f), flushed after every pose.
class TumWriter {
 public:
  explicit TumWriter(const std::string& path);
  void write(const TumPose& pose);
  void write(double t, const Eigen::Vector3d& p_G_I, const Eigen::Quaterniond& q_G_I) { write({t, p_G_I, q_G_I}); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
};

/// Reads a TUM file; '#' comment lines and blank lines are skipped, anything else malformed is a FileError.
std::vector<TumPose> read_tum(const std::string& path);

/// A CSV file with a header row; every row is flushed as it is written.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  /// Cells are written as given (quoted when they contain a comma, quote or newline). The count must match.
  void write_row(const std::vector<std::string>& cells);
  /// Numbers with %.9g (NaN as "nan").
  void write_row(const std::vector<double>& values);
  size_t columns() const { return columns_; }
  const std::string& path() const { return path_; }
  /// The text of one numeric cell, for rows that mix text and numbers.
  static std::string cell(double value);

 private:
  std::string path_;
  std::ofstream out_;
  size_t columns_;
};

/// Binary PCD v0.7 with fields x y z float32 (readable by PCL, CloudCompare, pcl_viewer).
void write_pcd(const std::string& path, const std::vector<Eigen::Vector3f>& points);

/// The same file written as the points come, in constant memory: they are appended to `path`.part, and save()
/// writes `path` (byte for byte what write_pcd writes for the points so far) through `path`.tmp and a rename, so
/// that a reader never sees a torn file; points may be added after a save. finish() saves and removes the part
/// file; so does the destructor when the last save holds every point (otherwise the part file is left with the
/// raw x y z float32 triples, as when the process is killed).
class PcdStreamWriter {
 public:
  explicit PcdStreamWriter(const std::string& path);
  ~PcdStreamWriter();
  PcdStreamWriter(const PcdStreamWriter&) = delete;
  PcdStreamWriter& operator=(const PcdStreamWriter&) = delete;
  void add(const Eigen::Vector3f& p);
  size_t size() const { return count_; }
  /// Throws FileError naming the file.
  void save();
  void finish();

 private:
  std::string path_, part_;
  std::ofstream out_;
  size_t count_ = 0;
  size_t saved_ = SIZE_MAX;  ///< points in the last saved file (none saved: SIZE_MAX)
  bool finished_ = false;
};
/// Reads a PCD whose first three fields are x y z float32 (DATA binary or ascii); other layouts: FileError.
std::vector<Eigen::Vector3f> read_pcd(const std::string& path);

}  // namespace liuw::io
