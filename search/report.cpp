#include "search/report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_for_each.h>
#include <tbb/task_arena.h>

#include "search/picture.h"
#include "search/viewer.h"
#include "sim/input.h"

namespace mldm::search {

namespace {

std::string Fixed(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

std::string Num(double v) {  // the shortest text of a cell bound
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string StateText(const std::string& system, const std::string& state) {
  if (state.empty()) return "-";
  if (system == "robot") return state + (state == "none" ? " (no policy)" : " policy");
  return state;
}

}  // namespace

std::string PlaceText(const ClusterKey& key, double cell, const std::string& system) {
  const std::string unit = system == "robot" ? " m" : "";
  const auto x = static_cast<double>(key.cell_x), y = static_cast<double>(key.cell_y);
  // A plugin's system: x is the step of the failure (search/plugin.h).
  if (system != "robot" && system != "walk1d")
    return cell == 1.0 ? "step " + Num(x) : "steps " + Num(x * cell) + " to " + Num((x + 1) * cell);
  std::string text = "x " + Num(x * cell) + " to " + Num((x + 1) * cell) + unit;
  if (system == "robot") text += ", y " + Num(y * cell) + " to " + Num((y + 1) * cell) + unit;
  return text;
}

ReportInput MakeReportInput(const Checkpoint& ck, const std::vector<TreeResult>& partial) {
  ReportInput in;
  in.spec = ck.spec;
  in.clusters = ck.state.clusters;
  in.cases = ck.cases;
  in.trees = static_cast<std::int64_t>(ck.state.trees.size());
  in.iterations = ck.state.Iterations();
  in.sim_steps = ck.state.SimSteps();
  in.replay_steps = ck.state.ReplaySteps();
  in.failures_by_kind = ck.state.FailuresByKind();
  for (const auto& t : partial) {
    in.clusters.Merge(t.clusters);
    ++in.partial_trees;
    in.iterations += t.summary.iterations;
    in.sim_steps += t.summary.sim_steps;
    in.replay_steps += t.summary.replay_steps;
    for (const auto& [kind, n] : t.summary.failures_by_kind) in.failures_by_kind[kind] += n;
  }
  in.complete = ck.complete;
  in.elapsed_s = ck.elapsed_s;
  return in;
}

nlohmann::json ReportJson(const ReportInput& in) {
  const CampaignSpec& s = in.spec;
  nlohmann::json campaign = {{"label", s.label},         {"system", s.system.kind},
                             {"solver", s.solver},       {"seed", SeedText(s.seed)},
                             {"reset_seed", SeedText(s.reset_seed)},
                             {"tree_iterations", s.tree_iterations},
                             {"iterations", s.iterations}, {"hours", s.hours},
                             {"cell", s.cell}};
  if (s.system.kind == "robot") campaign["planner"] = s.system.planner;
  nlohmann::json clusters = nlohmann::json::array();
  int rank = 0;
  for (const Cluster* c : in.clusters.Ranked()) {
    ++rank;
    const auto written = in.cases.find(c->key);
    const bool has_case = written != in.cases.end() && written->second.Holds(c->best);
    nlohmann::json j = {{"rank", rank},
                        {"kind", c->key.kind},
                        {"cell", {c->key.cell_x, c->key.cell_y}},
                        {"place", PlaceText(c->key, in.clusters.cell(), s.system.kind)},
                        {"state", c->key.state},
                        {"count", c->count},
                        {"best_log_likelihood", c->best.trace.log_likelihood},
                        {"step", c->best.trace.EventStep()},
                        {"time_s", c->best.time_s},
                        {"x", c->best.x},
                        {"y", c->best.y},
                        {"tree", c->best.tree},
                        {"case", has_case ? nlohmann::json(written->second.file) : nlohmann::json(nullptr)},
                        {"picture", nullptr}};
    clusters.push_back(std::move(j));
  }
  nlohmann::json doc = {{"format", kReportFormat},
                        {"campaign", campaign},
                        {"complete", in.complete},
                        {"trees", in.trees},
                        {"partial_trees", in.partial_trees},
                        {"iterations", in.iterations},
                        {"sim_steps", in.sim_steps},
                        {"replay_steps", in.replay_steps},
                        {"failures", in.clusters.failures()},
                        {"failures_by_kind", in.failures_by_kind},
                        {"best_log_likelihood", nullptr},
                        {"clusters", clusters}};
  if (!clusters.empty()) doc["best_log_likelihood"] = clusters.front()["best_log_likelihood"];
  const double it_s = in.session_s > 0 ? static_cast<double>(in.session_iterations) / in.session_s : 0.0;
  const double st_s = in.session_s > 0 ? static_cast<double>(in.session_sim_steps) / in.session_s : 0.0;
  doc["timing"] = {{"elapsed_s", in.elapsed_s}, {"session_s", in.session_s}, {"iterations_per_s", it_s},
                   {"sim_steps_per_s", st_s}, {"ranks", in.ranks}, {"threads", in.threads}};
  return doc;
}

ReportFiles WriteReport(const std::string& dir, const ReportInput& in, int threads) {
  ReportFiles files;
  files.doc = ReportJson(in);
  const std::vector<const Cluster*> ranked = in.clusters.Ranked();
  const std::size_t pictures =
      in.max_pictures < 0 ? ranked.size() : std::min(ranked.size(), static_cast<std::size_t>(in.max_pictures));

  // The pictures: each representative replayed (a robot with recording on) and drawn.
  std::vector<std::string> picture(ranked.size());
  std::vector<nlohmann::json> episode(ranked.size());  // the viewer's, robot campaigns
  if (pictures > 0) {
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(dir) / "pictures", ec);
    if (ec) throw sim::InputError((std::filesystem::path(dir) / "pictures").string(), "", "", "cannot create the folder: " + ec.message());
    const SystemFactory factory(in.spec.system, "search");  // one world for every picture
    auto draw = [&](std::size_t i) {
      const Cluster& c = *ranked[i];
      std::unique_ptr<System> system = factory.Make();  // fresh: drawing records
      Case cs;
      cs.system = in.spec.system;
      cs.trace = c.best.trace;
      cs.event = {true, c.key.kind, c.best.time_s, c.best.x, c.best.y};
      sim::RenderOptions options;
      options.max_side_px = 1200;
      const std::string file = PictureFileName(c.key);
      DrawCase(*system, cs, "cluster " + std::to_string(i + 1), (std::filesystem::path(dir) / file).string(),
               options, /*fit_episode=*/true);
      picture[i] = file;
      if (in.spec.system.kind == "robot") episode[i] = EpisodeViewData(cs, "search");
    };
    if (threads == 1) {
      for (std::size_t i = 0; i < pictures; ++i) draw(i);
    } else {
      tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
      arena.execute([&] { tbb::parallel_for(std::size_t{0}, pictures, draw); });
    }
  }
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    if (picture[i].empty()) continue;
    files.doc["clusters"][i]["picture"] = picture[i];
    files.pictures.push_back((std::filesystem::path(dir) / picture[i]).string());
  }

  // report.md
  const CampaignSpec& s = in.spec;
  const nlohmann::json& d = files.doc;
  std::ostringstream md;
  md << "# Failure search: " << s.label << "\n\n";
  md << "Solver " << s.solver << ", master seed " << s.seed << ", reset seed " << s.reset_seed << ", "
     << in.trees << " trees of " << s.tree_iterations << " iterations";
  if (s.iterations > 0) md << " (budget " << s.iterations << " iterations)";
  else md << " (budget " << s.hours << " h)";
  md << ", failures clustered by kind, state and " << (s.system.kind == "robot"    ? Num(s.cell) + " m cells of the place"
                                                  : s.system.kind == "walk1d" ? "cells of " + Num(s.cell) + " in x"
                                                                              : "the failure's step, in cells of " + Num(s.cell)) << ". ";
  md << (in.complete ? "Complete." : "Not complete: interrupted (resume it with `--resume`).") << "\n\n";
  md << "| | |\n|---|---|\n";
  md << "| iterations | " << in.iterations << " |\n";
  md << "| simulator steps | " << in.sim_steps << " |\n";
  md << "| failures | " << d["failures"].get<std::int64_t>() << " (" << (in.failures_by_kind.empty() ? "none" : KindCounts(in.failures_by_kind)) << ") |\n";
  md << "| clusters | " << ranked.size() << " |\n";
  if (in.partial_trees > 0) md << "| trees stopped early | " << in.partial_trees << " (their failures are included) |\n";
  md << "| wall-clock time | " << Fixed(in.elapsed_s, 1) << " s (" << in.ranks << " process" << (in.ranks == 1 ? "" : "es")
     << " x " << in.threads << " thread" << (in.threads == 1 ? "" : "s") << ") |\n";
  md << "| this session | " << Fixed(d["timing"]["iterations_per_s"].get<double>(), 2) << " iterations/s, "
     << Fixed(d["timing"]["sim_steps_per_s"].get<double>(), 0) << " simulator steps/s |\n\n";
  if (s.system.kind == "robot" && pictures > 0)
    md << "Watch each cluster's episode in [report.html](report.html): a self-contained page that plays it back, "
          "with the planner's decisions and the disturbances (docs/USAGE.md).\n\n";
  md << "## Clusters\n\n";
  if (ranked.empty()) md << "No failure was found.\n";
  else {
    md << "Failures of the same kind, in the same cell and with the system in the same state; the most likely first. "
          "`count` is how many failure episodes the trees met in the cluster; the case file holds the most likely "
          "(`mldm-ast replay` checks it, `mldm-ast render` draws it).\n\n";
    md << "| # | kind | place | state | best log-likelihood | count | case |\n|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < ranked.size(); ++i) {
      const Cluster& c = *ranked[i];
      const nlohmann::json& cj = d["clusters"][i];
      md << "| " << i + 1 << " | " << c.key.kind << " | " << PlaceText(c.key, s.cell, s.system.kind) << " | "
         << StateText(s.system.kind, c.key.state) << " | " << Fixed(c.best.trace.log_likelihood, 2) << " | " << c.count
         << " | ";
      if (cj["case"].is_string()) md << "[" << cj["case"].get<std::string>() << "](" << cj["case"].get<std::string>() << ")";
      else md << "not written";
      md << " |\n";
    }
    md << "\n## Representatives\n\n";
    for (std::size_t i = 0; i < ranked.size(); ++i) {
      if (picture[i].empty()) continue;
      const Cluster& c = *ranked[i];
      md << "### " << i + 1 << ". " << c.key.kind;
      if (s.system.kind == "robot")
        md << " at (" << Fixed(c.best.x, 1) << ", " << Fixed(c.best.y, 1) << ") m, t = " << Fixed(c.best.time_s, 1) << " s";
      else
        md << " at step " << c.best.trace.EventStep() << ", x = " << Fixed(c.best.x, 2);
      md << ", " << StateText(s.system.kind, c.key.state) << "\n\n";
      md << "Log-likelihood " << Fixed(c.best.trace.log_likelihood, 2) << ", " << c.count << " failure"
         << (c.count == 1 ? "" : "s") << " in the cluster, found by tree " << c.best.tree << ".\n\n";
      md << "![cluster " << i + 1 << "](" << picture[i] << ")\n\n";
    }
    if (pictures < ranked.size()) md << "(Pictures of the " << pictures << " most likely clusters only.)\n";
  }

  // report.html: the cluster table and the episode viewer of each drawn cluster (robot only).
  if (s.system.kind == "robot") {
    std::vector<ViewerEntry> entries;
    for (std::size_t i = 0; i < ranked.size(); ++i) {
      if (episode[i].is_null()) continue;
      const Cluster& c = *ranked[i];
      const nlohmann::json& cj = d["clusters"][i];
      entries.push_back({{{"#", static_cast<int>(i + 1)}, {"kind", c.key.kind}, {"place", PlaceText(c.key, s.cell, s.system.kind)},
                          {"state", StateText(s.system.kind, c.key.state)}, {"log-likelihood", c.best.trace.log_likelihood},
                          {"count", c.count}, {"t (s)", c.best.time_s},
                          {"case", cj["case"].is_string() ? cj["case"].get<std::string>() : std::string("not written")}},
                         std::move(episode[i])});
    }
    if (!entries.empty()) {
      files.html = (std::filesystem::path(dir) / "report.html").string();
      WriteViewerPage(files.html, "Failure search: " + s.label, entries, {"#", "kind", "place", "state", "log-likelihood", "count", "t (s)", "case"});
    }
  }

  files.markdown = (std::filesystem::path(dir) / "report.md").string();
  files.json = (std::filesystem::path(dir) / "report.json").string();
  sim::WriteFileAtomic(files.json, [&](std::ostream& os) { os << files.doc.dump(1) << '\n'; });
  const std::string text = md.str();
  sim::WriteFileAtomic(files.markdown, [&](std::ostream& os) { os << text; });
  return files;
}

}  // namespace mldm::search
