#include "pipeline/core/robust.h"

#include <algorithm>
#include <cmath>

namespace vismap {

double TukeyWeight(double residual, double k) {
  const double a = std::abs(residual);
  if (a > k) return 0.0;
  const double u = 1.0 - (a / k) * (a / k);
  return u * u;
}

double TukeyCost(double residual, double k) {
  const double a = std::abs(residual);
  if (a > k) return k * k / 6.0;
  const double u = 1.0 - (a / k) * (a / k);
  return k * k / 6.0 * (1.0 - u * u * u);
}

double HuberWeight(double residual, double k) {
  const double a = std::abs(residual);
  return a < k ? 1.0 : k / a;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + mid);
  return 0.5 * (lower + upper);
}

double RobustSigma(const std::vector<double>& residual_norms, int dimension) {
  const int m = static_cast<int>(residual_norms.size());
  if (m <= dimension) return 0.0;
  std::vector<double> squared(residual_norms.size());
  for (size_t i = 0; i < residual_norms.size(); ++i) squared[i] = residual_norms[i] * residual_norms[i];
  return 1.4826 * (1.0 + 5.0 / (m - dimension)) * std::sqrt(Median(std::move(squared)));
}

}  // namespace vismap
