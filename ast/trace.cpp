#include "ast/trace.h"

#include <algorithm>

namespace mldm::ast {

double TotalLogLikelihood(const std::vector<double>& log_likelihoods) {
  double total = 0.0;
  for (double ll : log_likelihoods) total += ll;
  return total;
}

bool TopTraces::Admits(double log_likelihood) const {
  return static_cast<int>(traces_.size()) < k_ || log_likelihood > traces_.back().log_likelihood;
}

bool TopTraces::Insert(Trace trace) {
  if (!Admits(trace.log_likelihood)) return false;
  for (const auto& kept : traces_)
    if (kept.actions == trace.actions && kept.proposals == trace.proposals) return false;
  // After every kept trace of an equal or higher total: earlier finds win ties.
  const auto at = std::find_if(traces_.begin(), traces_.end(),
                               [&](const Trace& t) { return t.log_likelihood < trace.log_likelihood; });
  traces_.insert(at, std::move(trace));
  if (static_cast<int>(traces_.size()) > k_) traces_.pop_back();
  return true;
}

Trace Replay(Simulation& sim, const Trace& trace) {
  const std::vector<std::string> kinds = sim.EventKinds();
  sim.Reset(trace.reset_seed);
  Trace out;
  out.reset_seed = trace.reset_seed;
  out.distance = sim.Distance();
  for (std::size_t t = 0; t < trace.actions.size(); ++t) {
    const bool nominal = trace.proposals.empty();
    const StepResult r = nominal ? sim.Step(trace.actions[t]) : sim.StepUnder(trace.actions[t], trace.proposals[t]);
    out.actions.push_back(trace.actions[t]);
    if (!nominal) out.proposals.push_back(trace.proposals[t]);
    out.log_likelihoods.push_back(r.log_likelihood);
    out.distance = r.distance;
    if (r.event) {
      out.event = true;
      out.event_kind = kinds.at(static_cast<std::size_t>(r.event_kind));
    }
    if (r.event || r.done) break;
  }
  out.log_likelihood = TotalLogLikelihood(out.log_likelihoods);
  return out;
}

nlohmann::json ToJson(const Trace& trace) {
  nlohmann::json j = {{"reset_seed", trace.reset_seed},
                      {"actions", trace.actions},
                      {"log_likelihoods", trace.log_likelihoods},
                      {"log_likelihood", trace.log_likelihood},
                      {"event", trace.event},
                      {"event_kind", trace.event_kind},
                      {"event_step", trace.EventStep()},
                      {"distance", trace.distance}};
  if (!trace.proposals.empty()) {
    nlohmann::json& proposals = j["proposals"] = nlohmann::json::array();
    for (const auto& p : trace.proposals) proposals.push_back({{"mean", p.mean}, {"stddev", p.stddev}});
  }
  return j;
}

}  // namespace mldm::ast
