// A user's system as an mldm-ast plugin: a 2D Gaussian random walk from the origin that fails
// on leaving a disk. Built as a shared library against the installed package, it is run by the
// command line like walk1d:
//
//   mldm-ast stress --plugin ./libring_walk.so --system ring_walk --set radius=9 --steps 30000 --out found
//   mldm-ast replay --plugin ./libring_walk.so found/case-001-escape.json
//
// Its most likely failure is known exactly: T equal steps of length r / T (along any direction)
// have log-likelihood -r^2 / (2 sigma^2 T) - T log(2 pi sigma^2), best at T = 5 for r = 9,
// sigma = 1: -17.29.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "ast/plugin.h"

namespace {

using namespace mldm;

struct RingParams {
  double radius = 9.0;
  int horizon = 12;
  double sigma = 1.0;
};

class RingWalk final : public ast::Simulation {
 public:
  explicit RingWalk(const RingParams& p) : p_(p), nominal_{{"dx", 0.0, p.sigma}, {"dy", 0.0, p.sigma}} {}

  std::vector<ast::Disturbance> Disturbances() const override { return nominal_; }
  std::vector<std::string> EventKinds() const override { return {"escape"}; }
  void Reset(std::uint64_t) override { state_ = State{}; }
  ast::StepResult Step(std::uint64_t action_seed) override { return Advance(action_seed, nullptr); }
  bool AcceptsProposal() const override { return true; }
  ast::StepResult StepUnder(std::uint64_t action_seed, const ast::Proposal& proposal) override {
    return Advance(action_seed, &proposal);
  }
  std::span<const double> LastDisturbance() const override { return state_.drawn; }
  double Distance() const override { return std::max(0.0, p_.radius - std::hypot(state_.x, state_.y)); }
  std::shared_ptr<const ast::SimState> Save() const override { return std::make_shared<State>(state_); }
  void Restore(const ast::SimState& s) override { state_ = dynamic_cast<const State&>(s); }

 private:
  struct State : ast::SimState {
    double x = 0.0, y = 0.0;
    int t = 0;
    std::vector<double> drawn = {0.0, 0.0};
  };

  ast::StepResult Advance(std::uint64_t action_seed, const ast::Proposal* proposal) {
    const ast::DisturbanceSample d = ast::SampleDisturbance(action_seed, nominal_, proposal, state_.drawn);
    state_.x += state_.drawn[0];
    state_.y += state_.drawn[1];
    ++state_.t;
    ast::StepResult r;
    r.log_likelihood = d.log_likelihood;
    r.proposal_log_likelihood = d.proposal_log_likelihood;
    r.event = std::hypot(state_.x, state_.y) >= p_.radius;
    r.done = r.event || state_.t >= p_.horizon;
    r.distance = r.event ? 0.0 : Distance();
    return r;
  }

  RingParams p_;
  std::vector<ast::Disturbance> nominal_;
  State state_;
};

// The parameters, as --set radius=... and configuration files give them.
class RingBuilder final : public ast::SystemBuilder {
 public:
  void RegisterParams(sim::ConfigRegistry& r) override {
    r.Add("radius", &p_.radius, 0.01, 1e6, "the disk's radius: the walk fails on reaching it");
    r.Add("horizon", &p_.horizon, 1, 1000000, "steps in an episode");
    r.Add("sigma", &p_.sigma, 1e-6, 1e6, "the standard deviation of each step, per axis");
  }
  std::unique_ptr<ast::Simulation> Make() const override { return std::make_unique<RingWalk>(p_); }

 private:
  RingParams p_;
};

void Register(ast::PluginRegistrar& registrar) {
  // Its likeliest failure is a steady push outwards, which the cross-entropy method finds best
  // (docs/AST.md, "Which solver when"): stress runs it unless --solver says otherwise.
  registrar.Add({"ring_walk", "a 2D Gaussian random walk that fails on leaving a disk",
                 [] { return std::make_unique<RingBuilder>(); }, "cem"});
}

}  // namespace

MLDM_AST_PLUGIN(Register)
