#include "liuw/eval/error_stats.hpp"

#include <algorithm>
#include <cmath>

#include "liuw/eval/eval_error.hpp"

namespace liuw::eval {

ErrorStats compute_stats(const std::vector<double>& errors) {
  if (errors.empty()) throw EvalError("no errors to summarise (empty error array)");
  ErrorStats s;
  s.n = errors.size();
  const double n = static_cast<double>(s.n);
  double sum = 0.0;
  for (double e : errors) {
    sum += e;
    s.sse += e * e;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(s.sse / n);
  double var = 0.0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  const std::size_t mid = s.n / 2;
  s.median = (s.n % 2 == 1) ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]);
  return s;
}

}  // namespace liuw::eval
