#include "ast/progress.h"

namespace mldm::ast {

Progress::Progress(const SolverConfig& config, const Simulation& sim)
    : config_(config), event_kinds_(sim.EventKinds()), start_(std::chrono::steady_clock::now()), top_(config.top_k) {}

bool Progress::BudgetLeft() const {
  if (config_.monitor && !config_.monitor(stats_)) return false;
  const Budget& b = config_.budget;
  const int iterations = b.IterationLimit();
  if (iterations > 0 && stats_.iterations >= iterations) return false;
  if (b.sim_steps > 0 && stats_.sim_steps + stats_.terminal_revisits >= b.sim_steps) return false;
  if (b.seconds > 0.0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >= b.seconds)
    return false;
  return true;
}

StepResult Progress::Step(Simulation& sim, std::uint64_t action_seed, const Proposal* proposal) {
  ++stats_.sim_steps;
  return proposal ? sim.StepUnder(action_seed, *proposal) : sim.Step(action_seed);
}

StepResult Progress::Replay(Simulation& sim, std::uint64_t action_seed) {
  ++stats_.replay_steps;
  return sim.Step(action_seed);
}

void Progress::RecordFailure(int event_kind, double log_likelihood, double distance,
                             const std::function<Trace()>& make_trace) {
  const std::string& kind = event_kinds_.at(static_cast<std::size_t>(event_kind));
  ++stats_.failures_by_kind[kind];
  if (!top_.Admits(log_likelihood)) return;
  Trace trace = make_trace();
  trace.reset_seed = config_.reset_seed;
  trace.log_likelihood = log_likelihood;
  trace.event = true;
  trace.event_kind = kind;
  trace.distance = distance;
  if (!top_.Insert(std::move(trace))) return;
  const double best = top_.traces().front().log_likelihood;
  if (stats_.best_over_time.empty() || best > stats_.best_over_time.back().log_likelihood)
    stats_.best_over_time.push_back({stats_.sim_steps, best});
}

SolverResult Progress::Result() const {
  SolverResult r{top_.traces(), stats_};
  r.stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return r;
}

}  // namespace mldm::ast
