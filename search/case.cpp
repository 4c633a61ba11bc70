#include "search/case.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ast/solver.h"
#include "planner/registry.h"
#include "sim/config.h"
#include "sim/input.h"

namespace mldm::search {

namespace {

// As the case file writes it: the shortest text that reads back to the same double.
std::string Number(double v) { return nlohmann::json(v).dump(); }

}  // namespace

nlohmann::json CaseToJson(const Case& c) {
  nlohmann::json doc = {
      {"format", kCaseFormat},
      {"found_by",
       {{"solver", c.solver}, {"seed", SeedText(c.solver_seed)}, {"rank", c.rank}, {"parameters", c.solver_parameters}}},
      {"reset_seed", SeedText(c.trace.reset_seed)},
      {"actions", ast::SeedsToJson(c.trace.actions)},
      {"outcome",
       {{"event", c.trace.event_kind},
        {"step", c.trace.EventStep()},
        {"time_s", c.event.time_s},
        {"x", c.event.x},
        {"y", c.event.y},
        {"log_likelihoods", c.trace.log_likelihoods},
        {"log_likelihood", c.trace.log_likelihood},
        {"distance", c.trace.distance}}},
      {"fingerprint", FingerprintHex(c.fingerprint)}};
  AddSystemSpecJson(c.system, doc);
  if (!c.expect.empty()) doc["regression"] = {{"expect", c.expect}};
  if (!c.trace.proposals.empty()) doc["proposals"] = ast::ProposalsToJson(c.trace.proposals);
  return doc;
}

void WriteCase(const std::string& path, const Case& c) {
  const nlohmann::json doc = CaseToJson(c);
  sim::WriteFileAtomic(path, [&](std::ostream& os) { os << doc.dump(1) << '\n'; });
}

Case ParseCase(const nlohmann::json& doc, const std::string& file) {
  const sim::JsonNode root(doc, file);
  root.RequireObject();
  root.AllowOnly({"format", "system", "scenario", "planner", "configuration", "found_by", "reset_seed", "actions",
                  "proposals", "outcome", "fingerprint", "regression"});
  if (root.At("format").String() != kCaseFormat)
    root.At("format").Fail(std::string("expected \"") + kCaseFormat + "\"");
  Case c;
  c.system = SystemSpecFromJson(root);
  // The scenario and the configuration are checked by reading what they describe.
  ValidateSystemSpec(c.system, file);

  const sim::JsonNode found = root.At("found_by");
  found.AllowOnly({"solver", "seed", "rank", "parameters"});
  c.solver = found.At("solver").String();
  const auto& solvers = ast::SolverNames();
  if (std::find(solvers.begin(), solvers.end(), c.solver) == solvers.end())
    found.At("solver").Fail("expected mcts, random or cem");
  c.solver_seed = ParseSeedText(found.At("seed").String(), file, "found_by.seed");
  c.rank = static_cast<int>(found.At("rank").Integer(1, 1000000));
  const sim::JsonNode parameters = found.At("parameters");
  parameters.RequireObject();
  c.solver_parameters = parameters.json();
  {
    ast::SolverConfig solver;
    sim::ConfigRegistry registry;
    ast::RegisterSolverConfig(registry, solver, "");
    registry.Load(c.solver_parameters, file + ": found_by.parameters");
  }

  c.trace.reset_seed = ParseSeedText(root.At("reset_seed").String(), file, "reset_seed");
  if (root.At("actions").Size() > kMaxCaseActions)
    root.At("actions").Fail(std::to_string(root.At("actions").Size()) + " actions, more than the limit of " +
                            std::to_string(kMaxCaseActions));
  c.trace.actions = ast::SeedsFromJson(root.At("actions"));
  const std::size_t steps = c.trace.actions.size();
  if (root.Has("proposals")) c.trace.proposals = ast::ProposalsFromJson(root.At("proposals"), steps);

  const sim::JsonNode outcome = root.At("outcome");
  outcome.AllowOnly({"event", "step", "time_s", "x", "y", "log_likelihoods", "log_likelihood", "distance"});
  c.trace.event = true;
  c.trace.event_kind = outcome.At("event").String();
  if (c.trace.event_kind.empty()) outcome.At("event").Fail("expected the failure's kind");
  if (static_cast<std::size_t>(outcome.At("step").Integer(1, INT64_MAX)) != steps)
    outcome.At("step").Fail("the failure ends the episode: expected the number of actions, " + std::to_string(steps));
  c.event.happened = true;
  c.event.kind = c.trace.event_kind;
  c.event.time_s = outcome.At("time_s").Number();
  c.event.x = outcome.At("x").Number();
  c.event.y = outcome.At("y").Number();
  c.trace.log_likelihoods = ast::LogLikelihoodsFromJson(outcome.At("log_likelihoods"), outcome.At("log_likelihood"), steps);
  c.trace.log_likelihood = outcome.At("log_likelihood").Number();
  c.trace.distance = outcome.At("distance").NonNegative();

  const sim::JsonNode fingerprint = root.At("fingerprint");
  const std::string fp = fingerprint.String();
  if (fp.size() != 16 || !std::all_of(fp.begin(), fp.end(), [](char ch) { return std::isxdigit(static_cast<unsigned char>(ch)); }))
    fingerprint.Fail("expected 16 hex digits");
  c.fingerprint = std::stoull(fp, nullptr, 16);

  if (root.Has("regression")) {
    const sim::JsonNode regression = root.At("regression");
    regression.RequireObject();
    regression.AllowOnly({"expect"});
    const sim::JsonNode expect = regression.At("expect");
    c.expect = expect.String();
    if (c.expect != "failure" && c.expect != "pass") expect.Fail("expected \"failure\" or \"pass\"");
  }
  return c;
}

Case ReadCase(const std::string& path) { return ParseCase(sim::ReadJsonFile(path), path); }

std::unique_ptr<System> MakeCaseSystem(const Case& c, const std::string& file) {
  std::unique_ptr<System> system = MakeSystem(c.system, file);
  const std::vector<std::string> kinds = system->EventKinds();
  if (std::find(kinds.begin(), kinds.end(), c.trace.event_kind) == kinds.end()) {
    std::string list;
    for (const auto& k : kinds) list += (list.empty() ? "" : ", ") + k;
    throw sim::InputError(file, "outcome.event", "\"" + c.trace.event_kind + "\"", "expected one of " + list);
  }
  const std::size_t dims = system->Disturbances().size();
  if (!c.trace.proposals.empty() && c.trace.proposals.front().mean.size() != dims)
    throw sim::InputError(file, "proposals[0].mean", std::to_string(c.trace.proposals.front().mean.size()) + " values",
                          "the system has " + std::to_string(dims) + " disturbance dimensions");
  return system;
}

ReplayReport ReplayCase(System& system, const Case& c) {
  ReplayReport r;
  r.trace = ast::Replay(system, c.trace);
  r.event = system.Event();
  r.fingerprint = system.TrajectoryFingerprint();
  auto differ = [&](const std::string& field, const std::string& expected, const std::string& got) {
    r.differences.push_back(field + ": expected " + expected + ", got " + got);
  };
  const std::string got_kind = r.trace.event ? r.trace.event_kind : "no failure";
  if (got_kind != c.trace.event_kind) differ("outcome.event", c.trace.event_kind, got_kind);
  if (r.trace.actions.size() != c.trace.actions.size() || !r.trace.event)
    differ("outcome.step", std::to_string(c.trace.actions.size()),
           std::to_string(r.trace.actions.size()) + (r.trace.event ? "" : " steps without a failure"));
  if (r.event.happened) {
    if (r.event.time_s != c.event.time_s) differ("outcome.time_s", Number(c.event.time_s), Number(r.event.time_s));
    if (r.event.x != c.event.x) differ("outcome.x", Number(c.event.x), Number(r.event.x));
    if (r.event.y != c.event.y) differ("outcome.y", Number(c.event.y), Number(r.event.y));
  }
  const std::size_t common = std::min(r.trace.log_likelihoods.size(), c.trace.log_likelihoods.size());
  std::size_t unequal = 0, first = common;
  for (std::size_t t = 0; t < common; ++t)
    if (r.trace.log_likelihoods[t] != c.trace.log_likelihoods[t]) {
      if (unequal++ == 0) first = t;
    }
  if (unequal > 0) {
    differ("outcome.log_likelihoods[" + std::to_string(first) + "]", Number(c.trace.log_likelihoods[first]),
           Number(r.trace.log_likelihoods[first]) + " (" + std::to_string(unequal) + " of " + std::to_string(common) +
               " steps differ)");
    ++r.likelihood_differences;
  }
  if (r.trace.log_likelihood != c.trace.log_likelihood) {
    differ("outcome.log_likelihood", Number(c.trace.log_likelihood), Number(r.trace.log_likelihood));
    ++r.likelihood_differences;
  }
  if (r.trace.distance != c.trace.distance) differ("outcome.distance", Number(c.trace.distance), Number(r.trace.distance));
  if (r.fingerprint != c.fingerprint) differ("fingerprint", FingerprintHex(c.fingerprint), FingerprintHex(r.fingerprint));
  return r;
}

Case RescoredCase(Case c, const ReplayReport& r) {
  c.trace.log_likelihoods = r.trace.log_likelihoods;
  c.trace.log_likelihood = r.trace.log_likelihood;
  return c;
}

Case CaseFromTrace(System& system, const SystemSpec& spec, const ast::Trace& trace) {
  if (!trace.event) throw std::invalid_argument("CaseFromTrace: the trace is not a failure");
  Case c;
  c.system = spec;
  const ast::Trace again = ast::Replay(system, trace);
  if (!(again == trace))
    throw std::runtime_error("a failure found by the search did not replay the same: the " + system.Kind() +
                             " system is not deterministic");
  c.trace = trace;
  c.event = system.Event();
  c.fingerprint = system.TrajectoryFingerprint();
  if (!c.event.happened || c.event.kind != trace.event_kind)
    throw std::runtime_error("the " + system.Kind() + " system reports no event, or another kind, after a failure");
  return c;
}

}  // namespace mldm::search
