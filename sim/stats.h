/// @file
/// Small statistics used by the reports: means with Student-t intervals, and the special
/// functions behind them (the regularized incomplete beta function and its inverse), which
/// also give exact binomial (Clopper-Pearson) intervals.
#pragma once

#include <vector>

namespace mldm::sim {

/// I_x(a, b), the regularized incomplete beta function, for a, b > 0 and x in [0, 1]
/// (Lentz's continued fraction, to about 1e-14).
double RegularizedIncompleteBeta(double a, double b, double x);
/// The x with I_x(a, b) = p, by bisection refined to machine precision (monotone in x).
double InverseRegularizedIncompleteBeta(double a, double b, double p);
/// The p-quantile of the standard normal distribution (0 < p < 1): Phi^-1(p), by bisection on Phi (erfc is accurate
/// in the lower tail; the upper tail by symmetry) to the last bit; -inf at 0 and +inf at 1.
double NormalQuantile(double p);
/// Phi(z), the standard normal distribution function, as erfc(-z / sqrt 2) / 2.
double NormalCdf(double z);
/// The p-quantile of Student's t distribution with df degrees of freedom (df > 0, 0 < p < 1).
double StudentTQuantile(double p, double df);

struct Interval {
  double mean = 0.0, lo = 0.0, hi = 0.0;
  int n = 0;
};
/// The sample mean with its two-sided `level` Student-t interval (mean +- t * s / sqrt(n));
/// with one value the interval is the point itself, with none everything is 0.
Interval MeanInterval(const std::vector<double>& values, double level = 0.95);

}  // namespace mldm::sim
