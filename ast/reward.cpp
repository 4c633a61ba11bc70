#include "ast/reward.h"

namespace mldm::ast {

double StepReward(const RewardParams& params, const StepResult& step, double distance_before, bool last) {
  double r = step.log_likelihood;
  if (last && !step.event) r -= params.alpha + params.beta * step.distance;
  if (params.shaping > 0.0) r += params.shaping * (distance_before - params.gamma * step.distance);
  return r;
}

}  // namespace mldm::ast
