/// @file
/// Failure-probability estimators over the ast::Simulation interface (docs/ESTIMATE.md): plain
/// Monte Carlo with an exact binomial interval, importance sampling with a proposal fitted by the
/// cross-entropy method, and adaptive multilevel splitting on the distance to failure. Each is
/// deterministic given its seed, whatever the thread count, and spends a budget of simulator
/// steps, the unit in which the methods are compared.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <optional>

#include <nlohmann/json.hpp>

#include "ast/simulation.h"
#include "ast/solver.h"

namespace mldm::ast {

/// Builds a fresh, identical simulation (one per worker thread).
using SimulationFactory = std::function<std::unique_ptr<ast::Simulation>()>;
/// The systems an estimate integrates over, one factory each (the layouts of a world family,
/// say): every episode, and every splitting particle at its start, draws one uniformly.
using SimulationFactories = std::vector<SimulationFactory>;

/// What an estimate runs: the method, its budget and seeds, and each method's parameters
/// (docs/ESTIMATE.md, "From C++", tables them).
struct EstimateConfig {
  std::string method = "mc";  ///< mc | is | ams
  /// What the estimate may spend: simulator steps, every stage included (fitting, the pilot,
  /// replays). Named as the solvers' budget is (SolverConfig::budget.sim_steps); an estimate
  /// has no iteration or time budget (its result must not depend on the machine).
  struct Budget {
    std::int64_t sim_steps = 100000;  ///< simulator steps to spend, at least 1
  } budget;  ///< what the estimate may spend
  std::uint64_t seed = 1;        ///< the estimator's random stream
  /// Simulation::Reset's seed. Unset (the default): every episode, and every splitting particle
  /// at its start, draws its own from its stream, so that p integrates over the system's own
  /// randomness (the robot's sensor noise, odometry, slip, planner) too: the marginal
  /// probability. Set: every episode starts from Reset(reset_seed), and p is conditional on it.
  std::optional<std::uint64_t> reset_seed;
  int threads = 0;               ///< 0: all cores; the result does not depend on it
  int max_steps = kDefaultMaxSteps;  ///< an episode still running after this many steps counts as no failure (ast/solver.h)
  double level = 0.95;           ///< interval level
  /// Importance sampling: the cross-entropy fit.
  int ce_population = 200;       ///< episodes per cross-entropy iteration
  double ce_elite = 0.1;         ///< the share of a population the proposal is fitted to
  int ce_iterations = 10;        ///< at most this many fits
  double ce_budget_share = 0.3;  ///< at most this share of the budget goes to fitting
  int mixture = 2;               ///< Gaussian components of the proposal (elite episodes clustered)
  double defensive = 0.1;        ///< share of the nominal distribution in the final mixture
  double min_stddev = 1.0;       ///< floor of a proposal stddev, times the nominal one (1: no narrower than nominal)
  /// Adaptive multilevel splitting.
  int ams_particles = 100;       ///< particles per run
  /// Splitting runs, fixed before the first is run (their number must not depend on what they
  /// cost: a run's cost is correlated with its estimate). 0: from a pilot of a few runs, not
  /// counted in the estimate, as many as the rest of the budget pays for at their mean cost.
  int ams_runs = 0;
  int ams_bootstrap = 4000;      ///< resamples of the bootstrap-t interval over the runs
  int ams_snapshot_every = 1;    ///< store a particle's state every this many steps (replay between)
  int ams_max_iterations = 100000;  ///< the most levels a splitting run may take (a run stopped there is warned about)

  void Validate() const;  ///< sim::InputError (file "estimate") naming the field
};

/// The estimate of one failure kind's probability (Simulation::EventKinds).
struct KindEstimate {
  /// The kind's probability and its interval, as Estimate's.
  ///@{
  double p = 0.0, ci_low = 0.0, ci_high = 0.0;
  ///@}
  std::int64_t failures = 0;  ///< failing episodes of the kind (AMS: final particles of the kind that failed)
  /// AMS: a run's relative standard deviation for this kind, and the ideal sqrt(-ln p / N).
  ///@{
  double run_rel_sd = 0.0, ideal_run_rel_sd = 0.0;
  ///@}
};

/// A failure probability with its interval and the method's diagnostics: what
/// EstimateFailureProbability returns (its JSON, ToJson, is tabled in docs/ESTIMATE.md).
struct Estimate {
  std::string method;       ///< "mc", "is" or "ams"
  double p = 0.0;           ///< the estimate of P(failure)
  double std_error = 0.0;   ///< its standard error
  /// The interval at EstimateConfig::level: Clopper-Pearson (MC), normal with a bound when no
  /// failure was seen (IS), bootstrap-t over the runs (AMS).
  ///@{
  double ci_low = 0.0, ci_high = 0.0;
  ///@}
  double rel_error = 0.0;  ///< std_error / p (infinity when p = 0)
  /// What p is the probability of: the event, the randomness integrated over and what is held
  /// fixed, in a sentence for the output.
  std::string probability_of;
  std::int64_t sim_steps = 0;  ///< simulator steps spent, every stage included
  /// Episodes, the same word for every method: MC and IS, the final stage's episodes; AMS, its
  /// particles' episodes, initial and branched, over all runs (the sum of starts_by_system; not
  /// the pilot's, whose steps sim_steps counts).
  std::int64_t episodes = 0;
  std::int64_t runs = 0;      ///< AMS: splitting runs in the estimate (0 for MC and IS)
  /// Failing episodes: MC, IS, the final stage's; AMS, the final particles that failed, over all
  /// runs.
  std::int64_t failures = 0;
  std::map<std::string, KindEstimate> by_kind;  ///< per failure kind
  /// Importance sampling diagnostics.
  double ess = 0.0;               ///< (sum w)^2 / sum w^2 over the failing episodes' weights
  double max_weight_share = 0.0;  ///< the largest failing weight over their sum
  double weight_cv = 0.0;         ///< coefficient of variation of the weights w 1{failure}
  int ce_fits = 0;               ///< importance sampling: cross-entropy fits made
  std::int64_t fit_steps = 0;    ///< importance sampling: the steps the fit spent (in sim_steps)
  /// AMS: mean number of levels per run; the pilot's runs and steps (not in the estimate); runs
  /// that died out; each run's relative standard deviation (the estimate's relative error times
  /// sqrt(runs)) and the ideal one of splitting, sqrt(-ln p / particles).
  ///@{
  double levels = 0.0;
  std::int64_t pilot_runs = 0, pilot_steps = 0;
  std::int64_t extinct_runs = 0;
  double run_rel_sd = 0.0, ideal_run_rel_sd = 0.0;
  ///@}
  /// Per system of SimulationFactories (one entry with a single system): the episodes started
  /// in it (AMS: particles, initial and branched, over all runs), and the estimate of
  /// P(failure | that system) (MC: its failing share; IS: its weighted one; AMS: the mean of
  /// its stratum's runs, every particle of which starts in it).
  ///@{
  std::vector<std::int64_t> starts_by_system;
  std::vector<double> p_by_system;
  ///@}
  bool interrupted = false;  ///< stopped by EstimateHooks::cancel before its budget was spent
  /// What the reader should know before trusting the estimate (no failure seen, degenerate
  /// weights, few splitting runs, an interruption): one sentence each.
  std::vector<std::string> warnings;
};

/// Processes that share one estimate (MPI ranks, app/mpi.h): episode (or splitting run) i of
/// each batch is run by process i mod size, and every process gets every result, so that all of
/// them compute the estimate one process would have computed, bit for bit.
struct Processes {
  /// This process's rank, and how many processes share the estimate.
  ///@{
  int rank = 0, size = 1;
  ///@}
  /// Collective: every process's bytes, in rank order, on every process.
  std::function<std::vector<std::string>(const std::string&)> all_gather;
};

/// Where an estimate is, after each batch of episodes (or splitting runs).
struct EstimateProgress {
  std::string stage;             ///< "episodes", "fit" (importance sampling's cross-entropy fit), "pilot" or "runs"
  std::int64_t sim_steps = 0;    ///< counted so far, every stage included
  std::int64_t budget_sim_steps = 0;  ///< EstimateConfig::budget.sim_steps
  /// This stage's work so far: MC and IS, its episodes (runs 0); splitting, its runs and their
  /// particles' episodes.
  ///@{
  std::int64_t episodes = 0;
  std::int64_t runs = 0;
  ///@}
  std::int64_t failures = 0;     ///< this stage's failing episodes (splitting: failing final particles)
  std::int64_t planned = 0;      ///< splitting: this stage's runs, fixed before they ran
};

/// What an estimate has finished, so that it can be resumed (an estimate checkpoint,
/// docs/FORMATS.md): the result of every finished episode (or splitting run) of every stage, in
/// the estimator's own record format, in the order the stages began. An estimate given a journal
/// takes the results it holds instead of running them again and appends the ones it runs; since
/// each result is a function of its stage and index alone, the resumed estimate equals the one
/// run straight through, bit for bit, whatever the threads or processes of each session.
struct EstimateJournal {
  /// One stage's results, from index `first` on.
  struct Stage {
    std::int64_t first = 0;             ///< the index of records[0]
    std::vector<std::string> records;   ///< records[j]: the result of index first + j
  };
  std::vector<Stage> stages;  ///< in the order the stages began
  /// Where it was read from, for the errors on records that do not decode.
  std::string origin = "estimate checkpoint";
  /// The results held, over every stage.
  std::int64_t Records() const {
    std::int64_t n = 0;
    for (const auto& s : stages) n += static_cast<std::int64_t>(s.records.size());
    return n;
  }
};

/// What an estimate reports and takes while it runs, all optional: MPI processes, a stop flag,
/// live step counts, progress, and a journal for checkpoints.
struct EstimateHooks {
  const Processes* processes = nullptr;  ///< null: this process alone
  /// Polled while episodes run; once true (a signal handler's flag, say) the batch running is
  /// dropped and the estimate is over the batches finished before it (Estimate::interrupted).
  /// Under MPI a stop on any process stops all of them at the same batch.
  const std::atomic<bool>* cancel = nullptr;
  /// Counts every simulator step this process runs, as it runs them (dropped work included),
  /// for a live progress line.
  std::atomic<std::int64_t>* live_steps = nullptr;
  /// Called on this process after each batch.
  std::function<void(const EstimateProgress&)> progress;
  /// Read and extended (see EstimateJournal); null: nothing kept. Every process of an estimate
  /// must be given the same journal.
  EstimateJournal* journal = nullptr;
  /// Called on this process after each batch's results are appended to the journal (to write a
  /// checkpoint now and then).
  std::function<void(const EstimateJournal&)> journaled;
};

/// Estimates P(failure) of the system `factory` builds under its nominal disturbances, by
/// `config.method`, spending `config.budget.sim_steps` (config.Validate() first: a
/// sim::InputError). Deterministic given config.seed, whatever config.threads.
Estimate EstimateFailureProbability(const SimulationFactory& factory, const EstimateConfig& config,
                                    const EstimateHooks& hooks = {});
/// Over several systems (world layouts, say), each episode's drawn uniformly: p is their mean.
Estimate EstimateFailureProbability(const SimulationFactories& systems, const EstimateConfig& config,
                                    const EstimateHooks& hooks = {});

/// The estimator's fields of `estimate --json` (docs/ESTIMATE.md): non-finite numbers as null.
nlohmann::json ToJson(const Estimate& e);

/// Exact binomial (Clopper-Pearson) interval for k failures in n trials at `level`, two-sided:
/// with k = 0 the lower end is 0 and the upper 1 - ((1 - level) / 2)^(1/n), with k = n the
/// upper end is 1 and the lower ((1 - level) / 2)^(1/n).
struct BinomialInterval {
  double lo = 0.0;  ///< the lower end
  double hi = 1.0;  ///< the upper end
};
/// The interval above, for 0 <= k <= n; with n <= 0 (no trial), [0, 1].
BinomialInterval ClopperPearson(std::int64_t k, std::int64_t n, double level = 0.95);

}  // namespace mldm::ast
