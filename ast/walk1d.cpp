#include "ast/walk1d.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>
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

double Walk1dExactFailureProbability(double start, double threshold, int horizon, double sigma, int cells_per_sigma) {
  if (std::fabs(start) >= threshold) return 1.0;
  const double h = sigma / cells_per_sigma;
  const int n = static_cast<int>(std::ceil(2.0 * threshold / h));
  const double hh = 2.0 * threshold / n;  // cells tile (-threshold, threshold) exactly
  auto x = [&](int k) { return -threshold + (k + 0.5) * hh; };
  auto phi = [&](double d) { return std::exp(-0.5 * d * d / (sigma * sigma)) / (sigma * std::sqrt(2.0 * std::numbers::pi)); };
  // After the first step: the step's density itself, where the walk is still inside.
  std::vector<double> f(static_cast<std::size_t>(n)), g(f.size());
  for (int k = 0; k < n; ++k) f[static_cast<std::size_t>(k)] = phi(x(k) - start);
  const int reach = std::min(n, static_cast<int>(std::ceil(9.0 * sigma / hh)));
  std::vector<double> kernel(static_cast<std::size_t>(reach) + 1);
  for (int d = 0; d <= reach; ++d) kernel[static_cast<std::size_t>(d)] = phi(d * hh) * hh;
  for (int t = 2; t <= horizon; ++t) {
    for (int k = 0; k < n; ++k) {
      double s = 0.0;
      const int lo = std::max(0, k - reach), hi = std::min(n - 1, k + reach);
      for (int m = lo; m <= hi; ++m) s += f[static_cast<std::size_t>(m)] * kernel[static_cast<std::size_t>(std::abs(k - m))];
      g[static_cast<std::size_t>(k)] = s;
    }
    f.swap(g);
  }
  double survive = 0.0;
  for (double v : f) survive += v * hh;
  return std::clamp(1.0 - survive, 0.0, 1.0);
}

}  // namespace mldm::ast
