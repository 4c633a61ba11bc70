// Failure-probability estimators over the ast::Simulation interface (docs/ESTIMATE.md): plain
// Monte Carlo with an exact binomial interval, importance sampling with a proposal fitted by the
// cross-entropy method, and adaptive multilevel splitting on the distance to failure. Each is
// deterministic given its seed, whatever the thread count, and spends a budget of simulator
// steps, the unit in which the methods are compared.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ast/simulation.h"

namespace mldm::search {

// Builds a fresh, identical simulation (one per worker thread).
using SimulationFactory = std::function<std::unique_ptr<ast::Simulation>()>;

struct EstimateConfig {
  std::string method = "mc";  // mc | is | ams
  std::int64_t budget_steps = 100000;  // simulator steps, all included (fitting, replays)
  std::uint64_t seed = 1;        // the estimator's random stream
  std::uint64_t reset_seed = 1;  // Simulation::Reset: the estimate is of P(failure) given it
  int threads = 0;               // 0: all cores; the result does not depend on it
  int max_steps = 100000;        // an episode still running after this many steps counts as no failure
  double level = 0.95;           // interval level
  // Importance sampling: the cross-entropy fit.
  int ce_population = 200;       // episodes per cross-entropy iteration
  double ce_elite = 0.1;         // the share of a population the proposal is fitted to
  int ce_iterations = 10;        // at most this many fits
  double ce_budget_share = 0.3;  // at most this share of the budget goes to fitting
  int mixture = 2;               // Gaussian components of the proposal (elite episodes clustered)
  double defensive = 0.1;        // share of the nominal distribution in the final mixture
  double min_stddev = 1.0;       // floor of a proposal stddev, times the nominal one (1: no narrower than nominal)
  // Adaptive multilevel splitting.
  int ams_particles = 100;       // particles per run; runs are repeated to the budget
  int ams_snapshot_every = 1;    // store a particle's state every this many steps (replay between)
  int ams_max_iterations = 100000;

  void Validate() const;  // sim::InputError (file "estimate") naming the field
};

struct KindEstimate {
  double p = 0.0, ci_low = 0.0, ci_high = 0.0;
  std::int64_t failures = 0;
};

struct Estimate {
  std::string method;
  double p = 0.0;
  double std_error = 0.0;
  double ci_low = 0.0, ci_high = 0.0;
  double rel_error = 0.0;  // std_error / p (infinity when p = 0)
  std::int64_t sim_steps = 0;
  std::int64_t episodes = 0;  // MC and IS: final-stage episodes; AMS: runs
  std::int64_t failures = 0;  // failing episodes seen (MC, IS final stage; AMS: failing particles)
  std::map<std::string, KindEstimate> by_kind;
  // Importance sampling diagnostics.
  double ess = 0.0;               // (sum w)^2 / sum w^2 over the failing episodes' weights
  double max_weight_share = 0.0;  // the largest failing weight over their sum
  double weight_cv = 0.0;         // coefficient of variation of the weights w 1{failure}
  int ce_fits = 0;
  std::int64_t fit_steps = 0;
  // AMS: mean number of levels per run.
  double levels = 0.0;
  bool interrupted = false;  // stopped by EstimateHooks::cancel before its budget was spent
  std::vector<std::string> warnings;
};

// Processes that share one estimate (MPI ranks, app/mpi.h): episode (or splitting run) i of
// each batch is run by process i mod size, and every process gets every result, so that all of
// them compute the estimate one process would have computed, bit for bit.
struct Processes {
  int rank = 0, size = 1;
  // Collective: every process's bytes, in rank order, on every process.
  std::function<std::vector<std::string>(const std::string&)> all_gather;
};

// Where an estimate is, after each batch of episodes (or splitting runs).
struct EstimateProgress {
  std::string stage;             // "episodes", "fit" (importance sampling's cross-entropy fit) or "runs"
  std::int64_t sim_steps = 0;    // counted so far, every stage included
  std::int64_t budget_steps = 0;
  std::int64_t episodes = 0;     // this stage's episodes (splitting: runs)
  std::int64_t failures = 0;     // this stage's failing episodes (splitting: failing particles)
};

struct EstimateHooks {
  const Processes* processes = nullptr;  // null: this process alone
  // Polled while episodes run; once true (a signal handler's flag, say) the batch running is
  // dropped and the estimate is over the batches finished before it (Estimate::interrupted).
  // Under MPI a stop on any process stops all of them at the same batch.
  const std::atomic<bool>* cancel = nullptr;
  // Counts every simulator step this process runs, as it runs them (dropped work included),
  // for a live progress line.
  std::atomic<std::int64_t>* live_steps = nullptr;
  // Called on this process after each batch.
  std::function<void(const EstimateProgress&)> progress;
};

Estimate EstimateFailureProbability(const SimulationFactory& factory, const EstimateConfig& config,
                                    const EstimateHooks& hooks = {});

nlohmann::json ToJson(const Estimate& e);

// Exact binomial (Clopper-Pearson) interval for k failures in n trials at `level`; with k = 0
// the lower end is 0 and the upper the one-sided bound 1 - (1 - level)^(1/n).
struct BinomialInterval {
  double lo = 0.0, hi = 1.0;
};
BinomialInterval ClopperPearson(std::int64_t k, std::int64_t n, double level = 0.95);

}  // namespace mldm::search
