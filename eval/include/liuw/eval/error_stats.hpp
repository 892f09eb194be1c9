// Summary statistics of an error array, with numpy's conventions (population std, median of the two middle
// values for an even count), as evo's PE.get_all_statistics.
#pragma once

#include <cstddef>
#include <vector>

namespace liuw::eval {

struct ErrorStats {
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;  ///< population standard deviation (ddof = 0)
  double min = 0.0;
  double max = 0.0;
  double sse = 0.0;  ///< sum of squared errors
  std::size_t n = 0;
};

/// Throws EvalError on an empty array.
ErrorStats compute_stats(const std::vector<double>& errors);

}  // namespace liuw::eval
