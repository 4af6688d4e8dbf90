// Robust statistics of the thesis (§3.3.3): M-estimator weights and the robust scale.
#pragma once

#include <vector>

namespace vismap {

// Tuning constants for 95 % efficiency under Gaussian noise (thesis §3.3.3).
constexpr double kTukeyC = 4.6851;
constexpr double kHuberC = 1.345;

// Tukey biweight w(x) = (1 - (x/k)^2)^2 for |x| <= k, else 0 (Eq. 3.26 differentiated).
double TukeyWeight(double residual, double k);
// Tukey cost rho(x) of Eq. 3.26.
double TukeyCost(double residual, double k);
// Huber weight w(x) = 1 for |x| < k, else k / |x| (Eq. 3.25 differentiated).
double HuberWeight(double residual, double k);

// Robust standard deviation after Rousseeuw & Leroy (thesis Eq. 3.27):
//   sigma = 1.4826 (1 + 5 / (m - n)) sqrt(median(r_i^2))
// for m residual norms r_i of dimension n. Returns 0 for m <= n.
double RobustSigma(const std::vector<double>& residual_norms, int dimension);

// Median of a copy of the values (mean of the two middle ones for an even count).
double Median(std::vector<double> values);

}  // namespace vismap
