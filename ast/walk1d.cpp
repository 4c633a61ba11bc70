#include "ast/walk1d.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/input.h"

namespace mldm::ast {

void Walk1dParams::Validate() const {
  if (!(std::fabs(start) < threshold))
    throw sim::InputError("walk1d", "start", std::to_string(start),
                          "must be nearer to 0 than the threshold " + std::to_string(threshold));
}

void RegisterWalk1dParams(sim::ConfigRegistry& r, Walk1dParams& p, const std::string& k) {
  r.Add(k + "start", &p.start, -1e6, 1e6, "x_0");
  r.Add(k + "threshold", &p.threshold, 1e-6, 1e6, "the event: the walk gets this far from 0");
  r.Add(k + "horizon", &p.horizon, 1, 1000000, "steps in an episode");
  r.Add(k + "sigma", &p.sigma, 1e-6, 1e6, "standard deviation of a step");
}

Walk1d::Walk1d(const Walk1dParams& params) : params_(params), nominal_{{"step", 0.0, params.sigma}} {
  params_.Validate();
  Reset(0);
}

void Walk1d::Reset(std::uint64_t) {
  state_ = State{};
  state_.x = params_.start;
  state_.max_abs_x = std::fabs(params_.start);
}

double Walk1d::Distance() const { return std::max(0.0, params_.threshold - state_.max_abs_x); }

StepResult Walk1d::Advance(std::uint64_t action_seed, const Proposal* proposal) {
  const DisturbanceSample sample = SampleDisturbance(action_seed, nominal_, proposal, sample_);
  state_.last_step = sample_[0];
  state_.x += state_.last_step;
  state_.max_abs_x = std::max(state_.max_abs_x, std::fabs(state_.x));
  ++state_.t;
  StepResult r;
  r.log_likelihood = sample.log_likelihood;
  r.proposal_log_likelihood = sample.proposal_log_likelihood;
  r.event = std::fabs(state_.x) >= params_.threshold;
  r.done = r.event || state_.t >= params_.horizon;
  r.distance = Distance();
  return r;
}

std::shared_ptr<const SimState> Walk1d::Save() const { return std::make_shared<State>(state_); }

void Walk1d::Restore(const SimState& state) {
  const auto* s = dynamic_cast<const State*>(&state);
  if (!s) throw std::invalid_argument("Walk1d::Restore: not a Walk1d state");
  state_ = *s;
}

}  // namespace mldm::ast
