// Small text-file helpers shared by the readers: open-or-throw and number parsing with file:line errors.
#pragma once

#include <cstddef>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace liuw::eval {

/// Opens `path` for reading or throws EvalError("cannot open ...").
std::ifstream open_input(const std::string& path, const std::string& what);

/// Splits on any of `separators`, dropping empty tokens when `skip_empty` (whitespace-separated files).
std::vector<std::string> split(const std::string& line, const std::string& separators, bool skip_empty);

/// Parses a finite double or throws EvalError naming path:line and the field.
double parse_number(const std::string& token, const std::string& path, int line, const std::string& field);

/// Strips leading/trailing whitespace (and a trailing '\r').
std::string trim(const std::string& s);

/// A CSV file with a header row (scans.csv, consistency CSVs): columns by name, rows checked against the header, every
/// error naming the file and line.
class CsvReader {
 public:
  /// Opens `path` and reads its header, or throws EvalError ("cannot open <what>", "empty file").
  CsvReader(const std::string& path, const std::string& what);
  /// The index of column `name`, or an EvalError naming the file and `hint` (what kind of file has it).
  std::size_t column(const std::string& name, const std::string& hint = "") const;
  bool has(const std::string& name) const { return index_.count(name) != 0; }
  /// The next non-empty row into `fields`; false at the end. A row shorter than the header is an EvalError.
  bool next(std::vector<std::string>& fields);
  /// Field `col` of the current row as a finite number (EvalError naming file:line and the column).
  double number(const std::vector<std::string>& fields, std::size_t col) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::vector<std::string> names_;
  std::map<std::string, std::size_t> index_;
  int line_ = 1;
};

}  // namespace liuw::eval
