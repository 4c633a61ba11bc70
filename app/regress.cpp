#include "app/regress.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <system_error>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/common.h"
#include "search/case.h"
#include "search/regression.h"
#include "sim/input.h"

namespace mldm {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// A case given to `regress add`, and what becomes of it.
struct Addition {
  std::string source;    // the file given
  search::Case c;        // with its expectation set
  std::string target;    // the suite's file it goes to; empty: skipped
  std::string note;      // why it is skipped, or what it replaces
  search::ExpectationCheck check;
  double seconds = 0.0;  // the check's replay
};

// A case already in the suite.
struct Entry {
  std::string path;
  search::Case c;
};

}  // namespace

int RegressAdd(const RegressAddArgs& a) {
  const std::string dir = a.dir.empty() ? search::kDefaultRegressionDir : a.dir;
  if (a.cases.empty()) throw sim::InputError("regress add", "", "", "give at least one case file");
  if (!a.expect.empty() && a.expect != "failure" && a.expect != "pass")
    throw sim::InputError("--expect", "", a.expect, "expected failure or pass");
  std::error_code ec;
  const bool dir_exists = std::filesystem::exists(dir, ec);
  if (dir_exists && !std::filesystem::is_directory(dir, ec)) throw sim::InputError(dir, "--dir", dir, "not a directory");

  // Everything is read and checked before anything is written.
  std::vector<Entry> suite;
  if (dir_exists)
    for (const auto& file : search::RegressionFiles(dir)) suite.push_back({file, search::ReadCase(file)});

  std::vector<Addition> additions;
  for (const auto& source : a.cases) {
    Addition add;
    add.source = source;
    add.c = search::ReadCase(source);
    search::MakeCaseSystem(add.c, source);  // the event kind and proposals against the system
    add.c.expect = !a.expect.empty() ? a.expect : (!add.c.expect.empty() ? add.c.expect : "failure");

    const Addition* earlier = nullptr;
    for (const auto& other : additions)
      if (search::SameReplayInputs(other.c, add.c)) earlier = &other;
    const Entry* existing = nullptr;
    for (const auto& e : suite)
      if (search::SameReplayInputs(e.c, add.c)) existing = &e;
    if (earlier != nullptr) {
      if (earlier->c.expect != add.c.expect)
        throw sim::InputError(source, "", "", "the same case as " + earlier->source + ", given with another expectation");
      add.note = "the same case as " + earlier->source;
    } else if (existing != nullptr && existing->c.expect == add.c.expect) {
      add.note = "already in the suite as " + existing->path;
    } else if (existing != nullptr) {
      if (!a.replace)
        throw sim::InputError(source, "regression.expect", "\"" + add.c.expect + "\"",
                              "already in the suite as " + existing->path + " expecting " + existing->c.expect +
                                  "; give --replace to change its expectation");
      add.target = existing->path;
      add.note = "was expecting " + existing->c.expect;
    } else {
      // Another case with the same name (the same recorded fingerprint, say, with another
      // configuration): the first free of NAME-2.json, NAME-3.json, ...
      const std::string name = search::RegressionFileName(add.c);
      const std::string stem = name.substr(0, name.size() - 5);
      auto taken = [&](const std::string& file) {
        for (const auto& e : suite)
          if (std::filesystem::path(e.path).filename() == file) return true;
        for (const auto& other : additions)
          if (!other.target.empty() && std::filesystem::path(other.target).filename() == file) return true;
        return false;
      };
      std::string file = name;
      for (int n = 2; taken(file); ++n) file = stem + "-" + std::to_string(n) + ".json";
      add.target = (std::filesystem::path(dir) / file).string();
    }
    additions.push_back(std::move(add));
  }

  // The expectations must hold now, or nothing is added.
  int refused = 0;
  for (auto& add : additions) {
    if (add.target.empty() || a.no_check) continue;
    const auto start = Clock::now();
    std::unique_ptr<search::System> system = search::MakeCaseSystem(add.c, add.source);
    add.check = search::CheckExpectation(*system, add.c);
    add.seconds = SecondsSince(start);
    if (!add.check.holds) {
      std::printf("%s: not added: %s\n", add.source.c_str(), add.check.reason.c_str());
      ++refused;
    }
  }
  if (refused > 0) {
    std::printf("nothing added: %d case%s would fail at once (--no-check adds them anyway)\n", refused,
                refused == 1 ? "" : "s");
    return 1;
  }

  sim::PrepareOutputDirectory(dir, "--dir");
  int added = 0, skipped = 0;
  for (const auto& add : additions) {
    if (add.target.empty()) {
      std::printf("%s: skipped: %s\n", add.source.c_str(), add.note.c_str());
      ++skipped;
      continue;
    }
    search::WriteCase(add.target, add.c);
    ++added;
    std::string what = "expects " + add.c.expect + ", recorded " + search::RecordedOutcomeText(add.c);
    if (!add.note.empty()) what += ", " + add.note;
    if (a.no_check) what += "; not checked";
    else {
      char took[64];
      std::snprintf(took, sizeof took, "; checked, replay %.2f s", add.seconds);
      what += took;
    }
    std::printf("added %s: %s\n", add.target.c_str(), what.c_str());
  }
  std::printf("%d added, %d already there\n", added, skipped);
  return 0;
}

namespace {

search::Case ReadRegressionCase(const std::string& path) {
  search::Case c = search::ReadCase(path);
  if (c.expect.empty())
    throw sim::InputError(path, "regression", "", "missing: not a case of the regression suite (regress add makes one)");
  return c;
}

struct Checked {
  std::string path;
  search::ExpectationCheck check;
  double seconds = 0.0;
};

Checked CheckFile(const std::string& path, const search::Case& c) {
  const auto start = Clock::now();
  std::unique_ptr<search::System> system = search::MakeCaseSystem(c, path);
  Checked out{path, search::CheckExpectation(*system, c), 0.0};
  out.seconds = SecondsSince(start);
  return out;
}

nlohmann::json CheckJson(const Checked& k) {
  return {{"case", k.path},       {"expect", k.check.expect}, {"holds", k.check.holds},
          {"now", k.check.now},   {"reason", k.check.reason}, {"seconds", k.seconds}};
}

}  // namespace

int RegressCheck(const std::string& path, bool json) {
  const search::Case c = ReadRegressionCase(path);
  const Checked k = CheckFile(path, c);
  if (json) std::cout << CheckJson(k).dump() << '\n';
  else std::printf("%s: %s: %s\n", path.c_str(), k.check.holds ? "ok" : "CHANGED", k.check.reason.c_str());
  return k.check.holds ? 0 : 1;
}

int RegressRun(const std::string& dir_arg, bool json) {
  const std::string dir = dir_arg.empty() ? search::kDefaultRegressionDir : dir_arg;
  const std::vector<std::string> files = search::RegressionFiles(dir);
  std::vector<search::Case> cases;
  for (const auto& f : files) cases.push_back(ReadRegressionCase(f));  // every file is read first

  const auto start = Clock::now();
  std::vector<Checked> results;
  std::size_t changed = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    results.push_back(CheckFile(files[i], cases[i]));
    const Checked& k = results.back();
    if (!k.check.holds) ++changed;
    std::fprintf(stderr, "[%zu/%zu] %s: %s (%.2f s)\n", i + 1, files.size(), files[i].c_str(),
                 k.check.holds ? "as expected" : "CHANGED", k.seconds);
  }
  const double wall = SecondsSince(start);

  if (json) {
    nlohmann::json out = {{"dir", dir}, {"cases", files.size()}, {"changed", changed}, {"wall_seconds", wall},
                          {"results", nlohmann::json::array()}};
    for (const auto& k : results) out["results"].push_back(CheckJson(k));
    std::cout << out.dump() << '\n';
  } else {
    if (changed > 0) {
      std::printf("| case | expected | now | reason |\n|---|---|---|---|\n");
      for (const auto& k : results)
        if (!k.check.holds)
          std::printf("| %s | %s | %s | %s |\n", std::filesystem::path(k.path).filename().string().c_str(),
                      k.check.expect.c_str(), k.check.now.c_str(), k.check.reason.c_str());
    }
    std::printf("%zu case%s, %zu changed (%s) in %.1f s\n", files.size(), files.size() == 1 ? "" : "s", changed,
                dir.c_str(), wall);
  }
  return changed > 0 ? 1 : 0;
}

int RegressRescore(const std::string& dir_arg) {
  const std::string dir = dir_arg.empty() ? search::kDefaultRegressionDir : dir_arg;
  const std::vector<std::string> files = search::RegressionFiles(dir);
  std::vector<search::Case> cases;
  for (const auto& f : files) cases.push_back(ReadRegressionCase(f));  // every file is read first
  std::size_t rescored = 0, changed = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const search::Case& c = cases[i];
    if (c.expect != "failure") continue;  // a pass case records no outcome its replay must give
    std::unique_ptr<search::System> system = search::MakeCaseSystem(c, files[i]);
    const search::ReplayReport r = search::ReplayCase(*system, c);
    if (r.Reproduced()) continue;
    if (!r.OnlyLikelihoodsDiffer()) {
      ++changed;
      std::printf("%s: not rescored, its trajectory changed: %s\n", files[i].c_str(), r.differences.front().c_str());
      continue;
    }
    search::WriteCase(files[i], search::RescoredCase(c, r));
    ++rescored;
    std::printf("%s: rescored, total log-likelihood %s -> %s\n", files[i].c_str(), FormatLl(c.trace.log_likelihood).c_str(),
                FormatLl(r.trace.log_likelihood).c_str());
  }
  std::printf("%zu cases, %zu rescored, %zu with another trajectory (%s)\n", files.size(), rescored, changed, dir.c_str());
  return changed > 0 ? 1 : 0;
}

std::function<int()> AddRegressCommand(CLI::App& app, CLI::App*& regress) {
  regress = app.add_subcommand("regress", "The regression suite of cases: add cases, check one, run them all");
  regress->require_subcommand(1);

  auto add_args = std::make_shared<RegressAddArgs>();
  auto* add = regress->add_subcommand(
      "add", "Copy cases into the suite with what their replay must give: failure (reproduces) or pass (no longer fails)");
  add->add_option("cases", add_args->cases, "Case files (mldm-ast/case@1)")->required();
  add->add_option("--expect", add_args->expect, "failure: it must reproduce exactly; pass: it must no longer fail (default: the case's own, else failure)")
      ->check(CLI::IsMember({"failure", "pass"}));
  add->add_option("--dir", add_args->dir, "The suite's directory")->default_str(search::kDefaultRegressionDir);
  add->add_flag("--replace", add_args->replace, "Change the expectation of a case already in the suite");
  add->add_flag("--no-check", add_args->no_check, "Add without replaying the cases to check their expectation now");

  auto check_path = std::make_shared<std::string>();
  auto check_json = std::make_shared<bool>(false);
  auto* check = regress->add_subcommand("check", "Replay one case of the suite: exit 0 when its expectation holds, 1 (with the reason) when not");
  check->add_option("case", *check_path, "A case of the suite")->required();
  check->add_flag("--json", *check_json, "Print one JSON object");

  auto run_dir = std::make_shared<std::string>();
  auto run_json = std::make_shared<bool>(false);
  auto* run = regress->add_subcommand("run", "Replay every case of the suite: a table of those whose outcome changed; exit 1 if any did");
  run->add_option("--dir", *run_dir, "The suite's directory")->default_str(search::kDefaultRegressionDir);
  run->add_flag("--json", *run_json, "Print one JSON object");

  auto rescore_dir = std::make_shared<std::string>();
  auto* rescore = regress->add_subcommand(
      "rescore", "Re-record the log-likelihoods of failure cases whose trajectory is unchanged (after a change of how failures are ranked)");
  rescore->add_option("--dir", *rescore_dir, "The suite's directory")->default_str(search::kDefaultRegressionDir);

  return [=]() -> int {
    if (rescore->parsed()) return RegressRescore(*rescore_dir);
    if (add->parsed()) return RegressAdd(*add_args);
    if (check->parsed()) return RegressCheck(*check_path, *check_json);
    if (run->parsed()) return RegressRun(*run_dir, *run_json);
    return 2;
  };
}

}  // namespace mldm
