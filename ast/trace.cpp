#include "ast/trace.h"

#include <algorithm>
#include <cctype>
#include <cstdint>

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

std::string SeedText(std::uint64_t seed) { return std::to_string(seed); }

std::uint64_t ParseSeedText(const std::string& text, const std::string& file, const std::string& field) {
  const std::string shown = "\"" + text + "\"";
  auto fail = [&](const std::string& problem) { throw sim::InputError(file, field, shown, problem); };
  std::uint64_t value = 0;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    if (text.size() > 18) fail("a hex seed has at most 16 digits");
    for (std::size_t i = 2; i < text.size(); ++i) {
      const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(text[i])));
      int digit = 0;
      if (c >= '0' && c <= '9') digit = c - '0';
      else if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
      else fail("expected a seed: decimal digits, or 0x and hex digits");
      value = value * 16 + static_cast<std::uint64_t>(digit);
    }
    return value;
  }
  if (text.empty() || text.size() > 20) fail("expected a seed: decimal digits (0 to 18446744073709551615), or 0x and hex digits");
  for (char c : text) {
    if (c < '0' || c > '9') fail("expected a seed: decimal digits, or 0x and hex digits");
    const auto digit = static_cast<std::uint64_t>(c - '0');
    if (value > (UINT64_MAX - digit) / 10) fail("a seed must be at most 18446744073709551615");
    value = value * 10 + digit;
  }
  return value;
}

nlohmann::json SeedsToJson(const std::vector<std::uint64_t>& seeds) {
  nlohmann::json list = nlohmann::json::array();
  for (std::uint64_t s : seeds) list.push_back(SeedText(s));
  return list;
}

std::vector<std::uint64_t> SeedsFromJson(const sim::JsonNode& list) {
  const std::size_t n = list.Size();
  if (n == 0) list.Fail("expected at least one action");
  std::vector<std::uint64_t> seeds;
  seeds.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const sim::JsonNode a = list.Index(i);
    if (!a.IsString()) a.Fail("expected a seed as a string (JSON numbers lose precision above 2^53)");
    seeds.push_back(ParseSeedText(a.String(), a.file(), a.path()));
  }
  return seeds;
}

nlohmann::json ProposalsToJson(const std::vector<Proposal>& proposals) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& p : proposals) list.push_back({{"mean", p.mean}, {"stddev", p.stddev}});
  return list;
}

std::vector<Proposal> ProposalsFromJson(const sim::JsonNode& list, std::size_t steps) {
  if (list.Size() != steps) list.Fail("expected one proposal per action (" + std::to_string(steps) + ")");
  std::vector<Proposal> out;
  out.reserve(steps);
  for (std::size_t i = 0; i < steps; ++i) {
    const sim::JsonNode p = list.Index(i);
    p.RequireObject();
    p.AllowOnly({"mean", "stddev"});
    Proposal q;
    const sim::JsonNode mean = p.At("mean"), stddev = p.At("stddev");
    for (std::size_t d = 0; d < mean.Size(); ++d) q.mean.push_back(mean.Index(d).Number());
    for (std::size_t d = 0; d < stddev.Size(); ++d) q.stddev.push_back(stddev.Index(d).Positive());
    if (q.mean.empty()) mean.Fail("expected one value per disturbance dimension");
    if (q.stddev.size() != q.mean.size()) stddev.Fail("expected as many values as mean");
    if (i > 0 && q.mean.size() != out.front().mean.size()) mean.Fail("every proposal has one value per disturbance dimension");
    out.push_back(std::move(q));
  }
  return out;
}

std::vector<double> LogLikelihoodsFromJson(const sim::JsonNode& list, const sim::JsonNode& total, std::size_t steps) {
  if (list.Size() != steps) list.Fail("expected one per action (" + std::to_string(steps) + ")");
  std::vector<double> out;
  out.reserve(steps);
  for (std::size_t i = 0; i < steps; ++i) out.push_back(list.Index(i).Number());
  if (total.Number() != TotalLogLikelihood(out))
    total.Fail("is not the sum of the log-likelihoods, " + nlohmann::json(TotalLogLikelihood(out)).dump());
  return out;
}

nlohmann::json TraceToJson(const Trace& t) {
  nlohmann::json j = {{"reset_seed", SeedText(t.reset_seed)}, {"actions", SeedsToJson(t.actions)},
                      {"log_likelihoods", t.log_likelihoods}, {"log_likelihood", t.log_likelihood},
                      {"event", t.event_kind}, {"distance", t.distance}};
  if (!t.proposals.empty()) j["proposals"] = ProposalsToJson(t.proposals);
  return j;
}

Trace TraceFromJson(const sim::JsonNode& root) {
  root.RequireObject();
  root.AllowOnly({"reset_seed", "actions", "log_likelihoods", "log_likelihood", "event", "distance", "proposals"});
  Trace t;
  t.reset_seed = ParseSeedText(root.At("reset_seed").String(), root.file(), root.At("reset_seed").path());
  t.actions = SeedsFromJson(root.At("actions"));
  const std::size_t steps = t.actions.size();
  t.log_likelihoods = LogLikelihoodsFromJson(root.At("log_likelihoods"), root.At("log_likelihood"), steps);
  t.log_likelihood = root.At("log_likelihood").Number();
  t.event_kind = root.At("event").String();
  t.event = !t.event_kind.empty();
  t.distance = root.At("distance").NonNegative();
  if (root.Has("proposals")) t.proposals = ProposalsFromJson(root.At("proposals"), steps);
  return t;
}

}  // namespace mldm::ast
