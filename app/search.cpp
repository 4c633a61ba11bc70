#include "app/search.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>
#include <tbb/info.h>

#include "app/mpi.h"
#include "search/campaign_runner.h"
#include "search/report.h"
#include "sim/input.h"

namespace mldm {

namespace {

std::string Duration(double s) {
  char text[64];
  if (s < 0) return "?";
  if (s < 60) std::snprintf(text, sizeof text, "%.0f s", s);
  else if (s < 3600) std::snprintf(text, sizeof text, "%d min %02d s", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  else std::snprintf(text, sizeof text, "%d h %02d min", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
  return text;
}

std::string StatusText(const std::string& label, const search::CampaignStatus& s, bool last, bool interrupted) {
  char head[256];
  std::snprintf(head, sizeof head, "%s: %s elapsed, %s left, %.*f it/s, %.0f steps/s, %lld iterations, trees %lld",
                label.c_str(), Duration(s.elapsed_s).c_str(), last ? "0 s" : Duration(s.remaining_s).c_str(),
                s.iterations_per_s < 100 ? 2 : 0, s.iterations_per_s, s.sim_steps_per_s,
                static_cast<long long>(s.iterations), static_cast<long long>(s.trees_done));
  std::string line = head;
  if (s.trees_total >= 0) line += " of " + std::to_string(s.trees_total);
  if (s.trees_running > 0) line += " (" + std::to_string(s.trees_running) + " running)";
  line += ", failures " + std::to_string(TotalCount(s.failures_by_kind));
  if (!s.failures_by_kind.empty()) line += " (" + KindCounts(s.failures_by_kind) + ")";
  if (s.has_best) line += ", best " + FormatLl(s.best_log_likelihood);
  line += ", " + std::to_string(s.clusters) + " clusters";
  if (s.cases_written > 0) line += ", " + std::to_string(s.cases_written) + " cases written";
  if (last && interrupted) line += ", interrupted";
  return line;
}

void RejectWithResume(const SearchArgs& a) {
  auto reject = [](bool given, const char* option) {
    if (given) throw sim::InputError(option, "", "", "not with --resume: the campaign comes from its checkpoint");
  };
  reject(!a.system.empty(), "--system");
  reject(!a.scenario.empty(), "--scenario");
  reject(!a.planner.empty(), "--planner");
  reject(!a.config.empty(), "--config");
  reject(!a.sets.empty(), "--set");
  reject(!a.solver.empty(), "--solver");
  reject(a.iterations != 0, "--iterations");
  reject(a.hours != 0.0, "--hours");
  reject(a.tree_iterations != 0, "--tree-iterations");
  reject(a.cell != 0.0, "--cell");
  reject(a.seed_given, "--seed");
  reject(a.reset_seed_given, "--reset-seed");
}

search::CampaignSpec SpecFromArgs(const SearchArgs& a) {
  const Setup setup = MakeSetup(a);
  search::CampaignSpec spec;
  spec.system = setup.spec;
  spec.label = setup.label;
  spec.solver = a.solver.empty() ? "mcts" : a.solver;
  spec.solver_config = setup.solver;
  spec.seed = a.seed;
  spec.reset_seed = a.reset_seed;
  const bool robot = spec.system.kind == "robot";
  // 0: not given. Every value given, a bad one too, goes to the spec, whose Validate is the
  // one place the budget's ranges are checked (for a checkpoint's spec as well).
  spec.tree_iterations = a.tree_iterations != 0 ? a.tree_iterations : (robot ? 100 : 1000);
  spec.iterations = a.iterations;
  spec.hours = a.hours;
  spec.cell = a.cell != 0.0 ? a.cell : (robot ? 5.0 : 1.0);
  spec.Validate();
  return spec;
}

// What a rank sends to rank 0 at the end.
nlohmann::json RankResultJson(const search::RunOutcome& r, std::int64_t session_iterations, std::int64_t session_steps) {
  nlohmann::json partial = nlohmann::json::array();
  for (const auto& t : r.partial) partial.push_back(search::TreeResultToJson(t));
  return {{"checkpoint", search::CheckpointToJson(r.checkpoint)},
          {"partial", partial},
          {"interrupted", r.interrupted},
          {"session_s", r.session_s},
          {"session_iterations", session_iterations},
          {"session_sim_steps", session_steps},
          {"not_written", r.not_written}};
}

}  // namespace

int Search(const SearchArgs& a) {
  const MpiPlace place = MpiPlaceFromEnvironment();
  const bool root = place.rank == 0;
  // Everything that can be wrong with the input is found before any communication, the same
  // on every rank; only rank 0 says so.
  search::CampaignSpec spec;
  std::string dir;
  search::Checkpoint resumed;
  bool resuming = false;
  try {
    if (place.size > 1 && !MpiAvailable())
      throw sim::InputError("mpirun", "", std::to_string(place.size) + " processes", "this build has no MPI");
    if (a.threads < 0 || a.threads > 4096) throw sim::InputError("--threads", "", std::to_string(a.threads), "must be in [0, 4096]");
    if (a.pictures < -1) throw sim::InputError("--pictures", "", std::to_string(a.pictures), "must be >= 0 (or -1: all)");
    if (!std::isfinite(a.checkpoint_s) || a.checkpoint_s <= 0 || a.checkpoint_s > 1e6)
      throw sim::InputError("--checkpoint-every", "", std::to_string(a.checkpoint_s), "must be in (0, 1e6] seconds");
    if (!a.resume.empty()) {
      RejectWithResume(a);
      if (!a.out.empty() && std::filesystem::path(a.out).lexically_normal() != std::filesystem::path(a.resume).lexically_normal())
        throw sim::InputError("--out", "", a.out, "differs from --resume " + a.resume + " (a campaign resumes in its directory)");
      dir = a.resume;
      const std::string path = search::CheckpointPath(dir, place.rank, place.size);
      if (!std::filesystem::exists(path))
        throw sim::InputError(path, "", "", place.size > 1 ? "no checkpoint of this rank (resume with the -np of the run)"
                                                           : "no checkpoint: not a campaign directory");
      resumed = search::ReadCheckpoint(path);
      spec = resumed.spec;
      resuming = true;
    } else {
      if (a.out.empty()) throw sim::InputError("--out", "", "", "give the campaign's directory");
      dir = a.out;
      spec = SpecFromArgs(a);
      for (const auto& path : {search::CheckpointPath(dir), search::CheckpointPath(dir, place.rank, place.size)})
        if (std::filesystem::exists(path))
          throw sim::InputError(path, "", "", "the directory holds a campaign already: --resume " + dir +
                                                  " continues it, or give another --out");
    }
  } catch (const sim::InputError&) {
    if (!root) return 2;
    throw;
  }

  MpiSession mpi(place);
  InterruptGuard guard;
  StatusLine line;
  const int threads = a.threads > 0 ? a.threads : static_cast<int>(tbb::info::default_concurrency());
  const std::string label = spec.label + ", " + spec.solver + (place.size > 1 ? ", rank 0 of " + std::to_string(place.size) : "");
  bool interrupted_seen = false;
  search::RunOptions options;
  options.out = dir;
  options.threads = threads;
  options.checkpoint_s = a.checkpoint_s;
  options.rank = place.rank;
  options.ranks = place.size;
  options.interrupted = [&] { return interrupted_seen = interrupted_seen || g_interrupted.load(); };
  if (root)
    options.progress = [&](const search::CampaignStatus& s, bool last) {
      if (last || line.Due()) line.Print(StatusText(label, s, last, interrupted_seen), last);
    };
  const std::int64_t iterations_before = resuming ? resumed.state.Iterations() : 0;
  const std::int64_t steps_before = resuming ? resumed.state.SimSteps() : 0;
  search::RunOutcome outcome = search::RunCampaign(spec, options, resuming ? &resumed : nullptr);
  std::int64_t session_iterations = outcome.checkpoint.state.Iterations() - iterations_before;
  std::int64_t session_steps = outcome.checkpoint.state.SimSteps() - steps_before;
  for (const auto& t : outcome.partial) {
    session_iterations += t.summary.iterations;
    session_steps += t.summary.sim_steps;
  }

  // Rank 0 gathers every rank's trees; the others are done.
  search::Checkpoint merged = outcome.checkpoint;
  std::vector<search::TreeResult> partial = outcome.partial;
  bool interrupted = outcome.interrupted;
  std::vector<std::string> not_written = outcome.not_written;
  double session_s = outcome.session_s;
  if (place.size > 1) {
    const std::vector<std::string> all = mpi.Gather(RankResultJson(outcome, session_iterations, session_steps).dump());
    // The other ranks' work is now rank 0's: they end quietly (a non-zero status would make
    // mpirun end the job, rank 0 too, before rank 0 has written the report), and rank 0 says
    // whether the campaign was interrupted.
    if (!root) return 0;
    const std::string merged_path = search::CheckpointPath(dir);
    merged = search::Checkpoint();
    merged.spec = spec;
    merged.state = search::CampaignState(spec.cell);
    merged.complete = true;
    if (std::filesystem::exists(merged_path)) merged.cases = search::ReadCheckpoint(merged_path).cases;
    partial.clear();
    session_iterations = session_steps = 0;
    for (std::size_t r = 0; r < all.size(); ++r) {
      const std::string origin = "rank " + std::to_string(r);
      const nlohmann::json doc = nlohmann::json::parse(all[r]);
      const search::Checkpoint ck = search::CheckpointFromJson(doc.at("checkpoint"), origin);
      merged.state.Merge(ck.state);
      merged.complete = merged.complete && ck.complete;
      merged.elapsed_s = std::max(merged.elapsed_s, ck.elapsed_s);
      for (const auto& t : doc.at("partial")) partial.push_back(search::TreeResultFromJson(t, origin));
      if (r > 0)  // rank 0's own are in not_written already
        for (const auto& p : doc.at("not_written")) not_written.push_back(origin + ": " + p.get<std::string>());
      interrupted = interrupted || doc.at("interrupted").get<bool>();
      session_s = std::max(session_s, doc.at("session_s").get<double>());
      session_iterations += doc.at("session_iterations").get<std::int64_t>();
      session_steps += doc.at("session_sim_steps").get<std::int64_t>();
    }
    // The cases of every cluster, then the merged checkpoint that lists them: it holds every
    // rank's trees, so a single process can resume or report it.
    search::Clusters all_clusters = merged.state.clusters;
    for (const auto& t : partial) all_clusters.Merge(t.clusters);
    const std::vector<std::string> p = search::WriteClusterCases(spec, all_clusters, dir, merged.cases, threads);
    not_written.insert(not_written.end(), p.begin(), p.end());
    search::WriteCheckpoint(merged_path, merged);
  }

  search::ReportInput input = search::MakeReportInput(merged, partial);
  input.ranks = place.size;
  input.threads = threads;
  input.session_s = session_s;
  input.session_iterations = session_iterations;
  input.session_sim_steps = session_steps;
  input.max_pictures = a.pictures;
  const search::ReportFiles files = search::WriteReport(dir, input, threads);
  for (const auto& p : not_written) std::cerr << "mldm-ast: warning: case not written: " << p << '\n';

  const nlohmann::json& d = files.doc;
  if (a.json) {
    std::vector<std::string> cases;
    for (const auto& c : d["clusters"])
      if (c["case"].is_string()) cases.push_back((std::filesystem::path(dir) / c["case"].get<std::string>()).string());
    nlohmann::json out = {{"clusters", d["clusters"]},
                          {"failures", d["failures"]},
                          {"failures_by_kind", d["failures_by_kind"]},
                          {"best_log_likelihood", d["best_log_likelihood"]},
                          {"iterations", d["iterations"]},
                          {"sim_steps", d["sim_steps"]},
                          {"trees", d["trees"]},
                          {"partial_trees", d["partial_trees"]},
                          {"complete", d["complete"]},
                          {"report", files.markdown},
                          {"report_json", files.json},
                          {"checkpoint", search::CheckpointPath(dir)},
                          {"cases", cases},
                          {"pictures", files.pictures},
                          {"timing", d["timing"]}};
    std::cout << out.dump() << '\n';
  } else {
    std::printf("%s, master seed %llu: %lld trees, %lld iterations, %lld simulator steps in %.1f s (%.*f iterations/s, %.0f steps/s)%s\n",
                (spec.label + ", " + spec.solver).c_str(), static_cast<unsigned long long>(spec.seed),
                static_cast<long long>(input.trees + input.partial_trees), static_cast<long long>(input.iterations),
                static_cast<long long>(input.sim_steps), input.elapsed_s,
                d["timing"]["iterations_per_s"].get<double>() < 100 ? 2 : 0, d["timing"]["iterations_per_s"].get<double>(),
                d["timing"]["sim_steps_per_s"].get<double>(), interrupted ? " (interrupted)" : "");
    std::printf("failures: %lld%s in %zu cluster%s\n", static_cast<long long>(d["failures"].get<std::int64_t>()),
                input.failures_by_kind.empty() ? "" : (" (" + KindCounts(input.failures_by_kind) + ")").c_str(),
                input.clusters.size(), input.clusters.size() == 1 ? "" : "s");
    if (!d["clusters"].empty()) {
      const auto& c = d["clusters"][0];
      std::printf("most likely: %s, %s, %s, log-likelihood %s%s\n", c["kind"].get<std::string>().c_str(),
                  c["place"].get<std::string>().c_str(), c["state"].get<std::string>().c_str(),
                  FormatLl(c["best_log_likelihood"].get<double>()).c_str(),
                  c["case"].is_string() ? (" (" + c["case"].get<std::string>() + ")").c_str() : "");
    }
    std::printf("report: %s%s%s\n", files.markdown.c_str(), files.html.empty() ? "" : ", ", files.html.c_str());
  }
  if (interrupted) {
    std::cerr << "mldm-ast: interrupted; the checkpoint and report hold what was found; --resume " << dir
              << " continues\n";
    return 130;
  }
  return not_written.empty() ? 0 : 1;
}

}  // namespace mldm
