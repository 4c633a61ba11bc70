// NBV, a next-best-view planner (after Bircher et al.'s receding-horizon NBV): viewpoints
// sampled around the robot, scored by their view gain discounted by distance, the best one
// that A* reaches kept until within planner.nbv.reach_m. It has no global layer: with nothing
// worth seeing nearby, it wanders to a random viewpoint.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "planner/planning_cycle.h"
#include "planner/registry.h"
#include "sim/rng.h"

namespace mldm::planner {

namespace {

struct NbvParams {
  int samples = 24;
  double radius_m = 10.0;
  double cost_lambda = 0.15;  // score = gain * exp(-lambda * path cost)
  double reach_m = 1.5;
  double min_gain_m2 = 2.0;
  std::string gain = "map";  // "map": unmapped area in view (Bircher et al.), or "coverage": uncovered
};

void RegisterNbv(sim::ConfigRegistry& r, NbvParams& p, const std::string& k) {
  r.Add(k + "samples", &p.samples, 1, 1000, "NBV viewpoint samples");
  r.Add(k + "radius_m", &p.radius_m, 1, 50, "NBV sampling radius");
  r.Add(k + "cost_lambda", &p.cost_lambda, 0, 10, "NBV score = gain * exp(-lambda * distance)");
  r.Add(k + "reach_m", &p.reach_m, 0.1, 20, "NBV viewpoint reached within this");
  r.Add(k + "min_gain_m2", &p.min_gain_m2, 0, 1000, "below this NBV picks a random viewpoint");
  r.Add(k + "gain", &p.gain, {"map", "coverage"}, "NBV's view gain: unmapped area (classic) or uncovered area");
}

class Nbv final : public Selector<Nbv> {
 public:
  Nbv(const NbvParams& params, std::uint64_t seed) : p_(params), rng_(seed, "planner") {}

  void Select(PlanningCycle& cycle, Decision& d) override {
    PolicyEval& e = d.local;  // the viewpoint is reported as the local policy
    const sim::Vec2 r = cycle.robot();
    const CostGrid& costs = cycle.costs();
    const bool keep = has_goal_ && sim::Norm(goal_ - r) > p_.reach_m && !costs.BlockedAt(goal_);
    std::vector<std::pair<double, sim::Vec2>> candidates;  // score, viewpoint
    if (keep) {
      candidates.emplace_back(1.0, goal_);
      d.reason = "committed";
    } else {
      const double gr = cycle.config().frontier.gain_radius_m;
      std::vector<std::pair<sim::Vec2, double>> views;  // viewpoint, distance
      for (int i = 0; i < p_.samples; ++i) {
        const double a = rng_.Uniform(-std::numbers::pi, std::numbers::pi);
        const double dist = rng_.Uniform(1.5, p_.radius_m);
        const sim::Vec2 p = r + sim::Vec2{std::cos(a), std::sin(a)} * dist;
        if (!costs.BlockedAt(p)) views.emplace_back(p, dist);
      }
      double best_gain = 0.0;
      auto score = [&](bool unknown_only) {
        candidates.clear();
        best_gain = 0.0;
        for (const auto& [p, dist] : views) {
          const double gain = ViewGain(cycle.map(), p, gr, unknown_only);
          best_gain = std::max(best_gain, gain);
          candidates.emplace_back(gain * std::exp(-p_.cost_lambda * dist), p);
        }
      };
      score(p_.gain == "map");
      // Nothing left to map nearby: what remains is covering it.
      if (best_gain < p_.min_gain_m2 && p_.gain == "map") score(false);
      // Nothing worth seeing nearby: NBV has no global layer, so it wanders to a random viewpoint.
      if (best_gain < p_.min_gain_m2)
        for (auto& c : candidates) c.first = rng_.Uniform();
      std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      d.reason = best_gain < p_.min_gain_m2 ? "random" : "best_view";
    }
    for (std::size_t i = 0; i < candidates.size() && i < 4 && !e.found; ++i) {
      e.goal = candidates[i].second;
      e.utility = candidates[i].first;
      e.found = cycle.PlanTo({e.goal}, e, 0.0);
    }
    has_goal_ = e.found;
    goal_ = e.goal;
    if (e.found) d.chosen = PolicyKind::kLocal;
  }
  bool HasGlobalLayer() const override { return false; }
  bool WatchesLocalIdle() const override { return false; }

 private:
  NbvParams p_;
  sim::Rng rng_;  // the viewpoints' samples
  sim::Vec2 goal_;
  bool has_goal_ = false;
};

}  // namespace

PlannerKind NbvPlannerKind() {
  return DefinePlannerKind<NbvParams, Nbv>("nbv", "NBV: the sampled viewpoint of most view gain, discounted by distance",
                                           RegisterNbv);
}

}  // namespace mldm::planner
