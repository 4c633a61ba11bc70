/// @file
/// What a simulation's random disturbances are: each dimension with its nominal Gaussian, the
/// Gaussian proposals that may replace it, and the sampling of one step's disturbance from a seed.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mldm::ast {

/// One dimension of a step's disturbance, nominally N(mean, stddev^2). A disturbance that is
/// not Gaussian (a rare slip, a dropped message) is described by the standard normal it is a
/// transform of; its likelihoods are then those of that normal.
struct Disturbance {
  std::string name;     ///< what the dimension is ("lead_accel_mps2"), for reports
  double mean = 0.0;    ///< the nominal mean
  double stddev = 1.0;  ///< the nominal standard deviation, > 0
};

/// A Gaussian per disturbance dimension that a step samples from instead of the nominal one
/// (the cross-entropy method fits it; importance sampling weights by nominal over proposal).
struct Proposal {
  std::vector<double> mean;    ///< one per disturbance dimension
  std::vector<double> stddev;  ///< one per disturbance dimension, each positive and finite

  /// The nominal distribution itself, as a proposal.
  static Proposal Nominal(std::span<const Disturbance> nominal);
  /// Equal means and standard deviations, dimension by dimension.
  bool operator==(const Proposal&) const = default;
};

/// log N(x; mean, stddev^2), exact (no approximation of the normalizing constant).
double NormalLogDensity(double x, double mean, double stddev);

/// The log-likelihoods of one step's values, as SampleDisturbance drew them.
struct DisturbanceSample {
  double log_likelihood = 0.0;           ///< sum over dimensions, under the nominal distribution
  double proposal_log_likelihood = 0.0;  ///< under the distribution the values were drawn from
};

/// Draws one value per dimension into `values` from a generator seeded with `seed`: from the
/// nominal distribution, or from `proposal` when it is given (it must have one mean and one
/// positive, finite standard deviation per dimension; std::invalid_argument otherwise). The same
/// seed and proposal always give the same values, on every platform.
DisturbanceSample SampleDisturbance(std::uint64_t seed, std::span<const Disturbance> nominal,
                                    const Proposal* proposal, std::vector<double>& values);

}  // namespace mldm::ast
