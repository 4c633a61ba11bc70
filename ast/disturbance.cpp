#include "ast/disturbance.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sim/rng.h"

namespace mldm::ast {

Proposal Proposal::Nominal(std::span<const Disturbance> nominal) {
  Proposal p;
  for (const auto& d : nominal) {
    p.mean.push_back(d.mean);
    p.stddev.push_back(d.stddev);
  }
  return p;
}

double NormalLogDensity(double x, double mean, double stddev) {
  static const double kHalfLogTwoPi = 0.5 * std::log(2.0 * std::numbers::pi);
  const double z = (x - mean) / stddev;
  return -0.5 * z * z - std::log(stddev) - kHalfLogTwoPi;
}

DisturbanceSample SampleDisturbance(std::uint64_t seed, std::span<const Disturbance> nominal,
                                    const Proposal* proposal, std::vector<double>& values) {
  const std::size_t n = nominal.size();
  if (proposal) {
    if (proposal->mean.size() != n || proposal->stddev.size() != n)
      throw std::invalid_argument("proposal has " + std::to_string(proposal->mean.size()) + " means and " +
                                  std::to_string(proposal->stddev.size()) + " standard deviations for " +
                                  std::to_string(n) + " disturbance dimensions");
    for (double s : proposal->stddev)
      if (!(s > 0.0) || !std::isfinite(s)) throw std::invalid_argument("proposal standard deviation " + std::to_string(s));
  }
  sim::Rng rng(seed);
  values.resize(n);
  DisturbanceSample sample;
  for (std::size_t i = 0; i < n; ++i) {
    const double mean = proposal ? proposal->mean[i] : nominal[i].mean;
    const double stddev = proposal ? proposal->stddev[i] : nominal[i].stddev;
    values[i] = rng.Normal(mean, stddev);
    sample.log_likelihood += NormalLogDensity(values[i], nominal[i].mean, nominal[i].stddev);
    if (proposal) sample.proposal_log_likelihood += NormalLogDensity(values[i], mean, stddev);
  }
  if (!proposal) sample.proposal_log_likelihood = sample.log_likelihood;
  return sample;
}

}  // namespace mldm::ast
