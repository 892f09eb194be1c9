// Small text-file helpers shared by the readers: open-or-throw and number parsing with file:line errors.
#pragma once

#include <fstream>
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

}  // namespace liuw::eval
