/// @file
/// What the estimators (ast/estimate.h) share: the episodes they run and their wire format,
/// the proposal mixture of importance sampling, the estimate's common ending, and each
/// estimator's entry point (monte_carlo.cpp, importance_sampling.cpp with cross_entropy.cpp,
/// splitting.cpp). Internal to the estimators: namespace estimation.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ast/disturbance.h"
#include "ast/batch_runner.h"
#include "ast/estimate.h"

namespace mldm::ast::estimation {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// A Gaussian mixture proposal shared by every step: component j draws dimension i of each step
/// from N(mean[j][i], stddev[j][i]^2); a component without a proposal is the nominal.
struct Mixture {
  std::vector<double> weight;
  std::vector<std::optional<ast::Proposal>> component;
};

void EncodeMixture(Bytes& b, const Mixture& m);
Mixture DecodeMixture(Reader& r);

/// One episode as the estimators keep it.
struct Episode {
  bool failed = false;
  int kind = 0;
  int system = 0;  ///< the system (layout) it ran in
  std::int64_t steps = 0;
  double log_w = 0.0;   ///< log p - log q(mixture)
  double score = 0.0;   ///< -distance at the end (0 at a failure)
  std::vector<double> sum, sum_sq;  ///< per dimension, over the steps
};

void EncodeEpisode(Bytes& b, const Episode& e);
Episode DecodeEpisode(Reader& r);

double LogSumExp(const std::vector<double>& v);

/// An episode from the root state; given up (its result meaningless) when cancelled.
/// Nominal without a mixture; under one, its component drawn by the episode's own stream, and
/// the weight log p - log q(mixture) with the per-dimension sums the cross-entropy fit needs.
/// It starts where Workers::StartOf(seed) says.
Episode RunEpisode(Workers& workers, std::uint64_t seed, const Mixture* mixture, int max_steps,
                   const std::vector<ast::Disturbance>& nominal, const EstimateHooks& hooks);

/// What an episode of this estimate can be: its results read back from a journal are checked
/// against it (a checkpoint edited or of another estimate must not index past an array).
struct EpisodeShape {
  std::size_t kinds = 0;
  int systems = 1;
  std::size_t dims = 0;
  int max_steps = 0;
  bool sums = false;  ///< under a mixture: the per-dimension sums are kept
  /// A problem, or nullptr.
  const char* operator()(const Episode& e) const;
};

/// Runs episodes first, first + 1, ... in parallel batches, in index order, until the budget of
/// steps is reached (the episode that reaches it is the last one counted): the same episodes
/// whatever the thread or process count. `spent` (steps of earlier stages) is for progress.
/// The episodes are one stage of the journal (Runner::BeginStage).
template <typename Run>
std::vector<Episode> RunToBudget(Runner& runner, const char* stage, Run run, const EpisodeShape& shape, std::int64_t budget,
                                 std::int64_t max_episodes, std::int64_t first = 0, std::int64_t spent = 0) {
  runner.BeginStage();
  std::vector<Episode> out;
  std::int64_t steps = 0, failures = 0;
  const std::int64_t batch = std::max<std::int64_t>(16, 4 * runner.Concurrency());
  for (std::int64_t i = first; steps < budget && static_cast<std::int64_t>(out.size()) < max_episodes; i += batch) {
    const std::int64_t n = std::min(batch, max_episodes - static_cast<std::int64_t>(out.size()));
    std::vector<Episode> eps;
    if (!runner.Map(i, n, run, EncodeEpisode, DecodeEpisode, shape, eps)) break;
    for (auto& e : eps) {
      if (steps >= budget || static_cast<std::int64_t>(out.size()) >= max_episodes) break;
      steps += e.steps;
      failures += e.failed;
      out.push_back(std::move(e));
    }
    runner.Report(stage, spent + steps, static_cast<std::int64_t>(out.size()), 0, failures);
  }
  return out;
}

std::int64_t Steps(const std::vector<Episode>& eps);
/// Estimate::starts_by_system and p_by_system from the episodes (weighted, for importance
/// sampling, by `weights`, one per episode).
void BySystem(Estimate& e, const std::vector<Episode>& eps, int systems, const std::vector<double>* weights = nullptr);
/// The relative error and the interruption, the same way for every estimator.
void Finish(Estimate& e, const Runner& runner);
/// No episode (or run) to estimate from (interrupted before the first batch, or no budget
/// left after a fit): p = 0 with the interval [0, 1], every kind too.
Estimate NoEstimate(Estimate e, const std::vector<std::string>& kinds, const Runner& runner);
/// Estimate::probability_of for the configuration and the systems.
std::string ProbabilityOf(const EstimateConfig& c, int systems);

/// The estimators.
Estimate MonteCarlo(Workers& workers, Runner& runner, const EstimateConfig& c, const std::vector<ast::Disturbance>& nominal,
                    const std::vector<std::string>& kinds);
Estimate ImportanceSampling(Workers& workers, Runner& runner, const EstimateConfig& c,
                            const std::vector<ast::Disturbance>& nominal, const std::vector<std::string>& kinds);
Estimate Splitting(Workers& workers, Runner& runner, const EstimateConfig& c, const std::vector<std::string>& kinds);

/// The cross-entropy method's pieces (cross_entropy.cpp).
/// k-means of the elite episodes' per-step mean disturbances into at most k groups, seeded by
/// farthest points from the best episode (deterministic): a label per episode.
std::vector<int> ClusterElite(const std::vector<const Episode*>& elite, int k);
/// The cross-entropy fit: each component of the new proposal is the likelihood-ratio weighted
/// Gaussian of the values its elite episodes drew, stddevs floored at min_stddev times the
/// nominal's; equal shares.
Mixture FitMixture(const std::vector<const Episode*>& elite, const std::vector<int>& label, int groups,
                   const std::vector<ast::Disturbance>& nominal, double min_stddev);

}  // namespace mldm::ast::estimation
