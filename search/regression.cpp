#include "search/regression.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "sim/input.h"

namespace mldm::search {

namespace {

// A case's name part: letters, digits and underscores only (hyphens separate the parts).
std::string NamePart(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out.empty() ? "unnamed" : out;
}

// The scenario as the command line names it: the family for seed 1 (`cave`), family_seed for
// another seed (`maze_3` for maze:3), a hand-written world by its name.
std::string ScenarioPart(const nlohmann::json& source) {
  if (source.is_object() && source.contains("generator") && source["generator"].is_object()) {
    const nlohmann::json& g = source["generator"];
    std::string family = g.contains("family") && g["family"].is_string() ? g["family"].get<std::string>() : "generated";
    std::string seed = "1";
    if (g.contains("seed")) seed = g["seed"].is_string() ? g["seed"].get<std::string>() : g["seed"].dump();
    return NamePart(seed == "1" ? family : family + "_" + seed);
  }
  if (source.is_object() && source.contains("name") && source["name"].is_string())
    return NamePart(source["name"].get<std::string>());
  return "scenario";
}

std::string Fixed(const char* format, double a, double b = 0.0, double c = 0.0) {
  char text[128];
  std::snprintf(text, sizeof text, format, a, b, c);
  return text;
}

std::string EventText(const std::string& system, const std::string& kind, std::size_t step, const EventInfo& e) {
  std::string out = kind + " at step " + std::to_string(step);
  if (!e.happened) return out;
  if (system == "walk1d") return out + Fixed(" (x = %.2f)", e.x);
  if (system != "robot") return out;  // a plugin's system: its event is the step itself
  return out + Fixed(" (t = %.1f s, at %.1f, %.1f)", e.time_s, e.x, e.y);
}

}  // namespace

std::string RecordedOutcomeText(const Case& c) {
  return EventText(c.system.kind, c.trace.event_kind, c.trace.EventStep(), c.event);
}

std::string ReplayOutcomeText(const Case& c, const ReplayReport& r) {
  if (!r.trace.event) return "no failure in " + std::to_string(r.trace.actions.size()) + " steps";
  return EventText(c.system.kind, r.trace.event_kind, r.trace.actions.size(), r.event);
}

ExpectationCheck CheckExpectation(System& system, const Case& c) {
  if (c.expect != "failure" && c.expect != "pass")
    throw std::invalid_argument("CheckExpectation: the case has no expectation (\"" + c.expect + "\")");
  ExpectationCheck check;
  check.expect = c.expect;
  check.replay = ReplayCase(system, c);
  const ReplayReport& r = check.replay;
  const std::string recorded = RecordedOutcomeText(c);
  const std::string replayed = ReplayOutcomeText(c, r);
  if (c.expect == "failure") {
    check.holds = r.Reproduced();
    if (check.holds) {
      check.now = "reproduces";
      check.reason = "reproduces: " + recorded + ", fingerprint " + FingerprintHex(c.fingerprint);
    } else {
      const bool same_failure = r.trace.event && r.trace.event_kind == c.trace.event_kind &&
                                r.trace.actions.size() == c.trace.actions.size();
      check.now = same_failure ? replayed + ", another trajectory" : replayed;
      check.reason = "expected " + recorded + " to reproduce, got " + replayed + "; " + r.differences.front();
      if (r.differences.size() > 1)
        check.reason += " (and " + std::to_string(r.differences.size() - 1) + " more difference" +
                        (r.differences.size() > 2 ? "s" : "") + ")";
    }
  } else {
    check.holds = !r.trace.event;
    check.now = replayed;
    if (check.holds)
      check.reason = "passes: " + replayed + "; the case recorded " + recorded;
    else if (r.trace.event_kind == c.trace.event_kind)
      check.reason = std::string("expected no failure, but it still fails: ") + replayed +
                     (r.Reproduced() ? ", exactly as recorded" : "");
    else
      check.reason = "expected no failure, but it fails another way: " + replayed + "; the case recorded " + recorded;
  }
  return check;
}

std::string RegressionFileName(const Case& c) {
  const std::string tail = NamePart(c.trace.event_kind) + "-" + FingerprintHex(c.fingerprint) + ".json";
  if (c.system.kind != "robot") return NamePart(c.system.kind) + "-" + tail;  // walk1d, a plugin's system
  return ScenarioPart(c.system.scenario) + "-" + NamePart(c.system.planner) + "-" + tail;
}

bool SameReplayInputs(const Case& a, const Case& b) {
  return a.system.kind == b.system.kind && a.system.scenario == b.system.scenario &&
         a.system.planner == b.system.planner && a.system.configuration == b.system.configuration &&
         a.trace.reset_seed == b.trace.reset_seed && a.trace.actions == b.trace.actions &&
         a.trace.proposals == b.trace.proposals;
}

std::vector<std::string> RegressionFiles(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) throw sim::InputError(dir, "", "", "no such directory");
  if (!std::filesystem::is_directory(dir, ec)) throw sim::InputError(dir, "", "", "not a directory");
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() != ".json") continue;
    if (!entry.is_regular_file(ec)) continue;
    files.push_back(entry.path().string());
  }
  if (ec) throw sim::InputError(dir, "", "", "cannot list the directory: " + ec.message());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace mldm::search
