// The motion modes of section V-D: LIU inside a UWB range sphere, LIO outside it, LIW outside and degenerate
// (eq. 18-19). kInit until the static initialiser has run.
#pragma once

namespace liuw {

enum class Mode { kInit = 0, kLIU, kLIO, kLIW };

inline const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::kInit: return "INIT";
    case Mode::kLIU: return "LIU";
    case Mode::kLIO: return "LIO";
    case Mode::kLIW: return "LIW";
  }
  return "?";
}

}  // namespace liuw
