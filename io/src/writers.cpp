// TUM, CSV and PCD result files.
#include "liuw/io/writers.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace liuw::io {
namespace {

std::ofstream open_for_writing(const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw FileError(path + ": cannot create the file");
  return out;
}

void check_written(const std::ofstream& out, const std::string& path) {
  if (!out) throw FileError(path + ": write failed (disk full?)");
}

std::string quote_csv(const std::string& cell) {
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string q = "\"";
  for (const char c : cell) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

TumWriter::TumWriter(const std::string& path) : path_(path), out_(open_for_writing(path)) {}

void TumWriter::write(const TumPose& pose) {
  char line[256];
  const Eigen::Quaterniond& q = pose.q_G_I;
  std::snprintf(line, sizeof line, "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", pose.t, pose.p_G_I.x(), pose.p_G_I.y(),
                pose.p_G_I.z(), q.x(), q.y(), q.z(), q.w());
  out_ << line;
  out_.flush();
  check_written(out_, path_);
}

std::vector<TumPose> read_tum(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path + ": cannot open the TUM file");
  std::vector<TumPose> poses;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    std::istringstream s(line);
    double v[8];
    for (double& x : v) s >> x;
    std::string extra;
    if (s.fail() || (s >> extra))
      throw FileError(path + ":" + std::to_string(n) + ": expected 8 numbers t x y z qx qy qz qw");
    TumPose p;
    p.t = v[0];
    p.p_G_I = {v[1], v[2], v[3]};
    p.q_G_I = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);
    if (!std::isfinite(p.t) || !p.p_G_I.allFinite() || !(std::abs(p.q_G_I.norm() - 1.0) < 1e-3)) {
      throw FileError(path + ":" + std::to_string(n) + ": non-finite value or non-unit quaternion");
    }
    p.q_G_I.normalize();
    poses.push_back(p);
  }
  return poses;
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), out_(open_for_writing(path)), columns_(columns.size()) {
  if (columns.empty()) throw FileError(path + ": a CSV file needs at least one column");
  write_row(columns);
}

void CsvWriter::write_row(const std::vector<std::string>& cells) {
  if (cells.size() != columns_) {
    throw FileError(path_ + ": row of " + std::to_string(cells.size()) + " cells, the header has " +
                    std::to_string(columns_));
  }
  std::string line;
  for (size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + quote_csv(cells[i]);
  out_ << line << '\n';
  out_.flush();
  check_written(out_, path_);
}

void CsvWriter::write_row(const std::vector<double>& values) {
  std::vector<std::string> cells;
  cells.reserve(values.size());
  for (const double v : values) cells.push_back(cell(v));
  write_row(cells);
}

std::string CsvWriter::cell(double value) {
  if (std::isnan(value)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", value);
  return buf;
}

namespace {

void write_pcd_header(std::ostream& out, size_t points) {
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH "
      << points << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points << "\nDATA binary\n";
}

}  // namespace

void write_pcd(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  std::ofstream out = open_for_writing(path);
  write_pcd_header(out, points.size());
  std::vector<float> block;
  block.reserve(points.size() * 3);
  for (const auto& p : points) block.insert(block.end(), {p.x(), p.y(), p.z()});  // little-endian host
  out.write(reinterpret_cast<const char*>(block.data()), static_cast<std::streamsize>(block.size() * sizeof(float)));
  out.flush();
  check_written(out, path);
}

PcdStreamWriter::PcdStreamWriter(const std::string& path)
    : path_(path), part_(path + ".part"), out_(open_for_writing(path + ".part")) {}

void PcdStreamWriter::add(const Eigen::Vector3f& p) {
  const float xyz[3] = {p.x(), p.y(), p.z()};  // little-endian host, as write_pcd
  out_.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
  ++count_;
}

PcdStreamWriter::~PcdStreamWriter() {
  if (finished_ || saved_ != count_) return;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(part_, ec);
}

void PcdStreamWriter::save() {
  if (finished_) throw FileError(path_ + ": saved after finish()");
  out_.flush();
  check_written(out_, part_);
  const std::string tmp = path_ + ".tmp";
  {
    std::ofstream out = open_for_writing(tmp);
    write_pcd_header(out, count_);
    std::ifstream in(part_, std::ios::binary);
    if (!in) throw FileError(part_ + ": cannot read the streamed points back");
    if (count_ > 0) out << in.rdbuf();
    out.flush();
    check_written(out, tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path_, ec);
  if (ec) throw FileError(path_ + ": cannot replace it with " + tmp + ": " + ec.message());
  saved_ = count_;
}

void PcdStreamWriter::finish() {
  if (finished_) return;
  save();
  finished_ = true;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(part_, ec);
}

namespace {

struct PcdHeader {
  std::vector<std::string> fields, types;
  std::vector<size_t> sizes, counts;
  size_t points = 0;
  std::string data;
};

PcdHeader read_pcd_header(std::istream& in, const std::string& path) {
  PcdHeader h;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string key, word;
    s >> key;
    std::vector<std::string> words;
    while (s >> word) words.push_back(word);
    auto numbers = [&](std::vector<size_t>& out) {
      for (const auto& w : words) out.push_back(std::strtoul(w.c_str(), nullptr, 10));
    };
    if (key == "FIELDS")
      h.fields = words;
    else if (key == "TYPE")
      h.types = words;
    else if (key == "SIZE")
      numbers(h.sizes);
    else if (key == "COUNT")
      numbers(h.counts);
    else if (key == "POINTS" && words.size() == 1)
      h.points = std::strtoul(words[0].c_str(), nullptr, 10);
    else if (key == "DATA" && words.size() == 1) {
      h.data = words[0];
      return h;
    }
  }
  throw FileError(path + ": not a PCD file (no DATA line)");
}

}  // namespace

std::vector<Eigen::Vector3f> read_pcd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open the PCD file");
  const PcdHeader h = read_pcd_header(in, path);
  const size_t nf = h.fields.size();
  if (nf < 3 || h.fields[0] != "x" || h.fields[1] != "y" || h.fields[2] != "z" || h.types.size() != nf ||
      h.sizes.size() != nf) {
    throw FileError(path + ": PCD fields must start with x y z");
  }
  size_t stride = 0;
  for (size_t i = 0; i < nf; ++i) stride += h.sizes[i] * (h.counts.size() == nf ? h.counts[i] : 1);
  for (size_t i = 0; i < 3; ++i) {
    if (h.types[i] != "F" || h.sizes[i] != 4) throw FileError(path + ": PCD x y z must be float32 (TYPE F SIZE 4)");
  }
  std::error_code ec;
  if (h.points > std::filesystem::file_size(path, ec))
    throw FileError(path + ": PCD data truncated (POINTS too large)");
  std::vector<Eigen::Vector3f> points(h.points);
  if (h.data == "binary") {
    std::vector<char> row(stride);
    for (auto& p : points) {
      if (!in.read(row.data(), static_cast<std::streamsize>(stride))) throw FileError(path + ": PCD data truncated");
      std::memcpy(p.data(), row.data(), 12);
    }
  } else if (h.data == "ascii") {
    std::string rest;
    for (auto& p : points) {
      if (!(in >> p.x() >> p.y() >> p.z())) throw FileError(path + ": PCD ascii data truncated or malformed");
      std::getline(in, rest);
    }
  } else {
    throw FileError(path + ": PCD DATA " + h.data + " is not supported (binary or ascii)");
  }
  return points;
}

}  // namespace liuw::io
