/// @file
/// The AST reward (Lee et al. 2020, Koren et al. 2018): the log-likelihood of each step's
/// disturbance, a penalty for an episode that ends without a failure, and optional shaping.
#pragma once

#include "ast/simulation.h"

namespace mldm::ast {

/// r_t = log p(x_t)                                         every step
///     - (alpha + beta * d(s_T))                            at the last step T, if no event
///     + shaping * (d(s_{t-1}) - gamma * d(s_t))            when shaping > 0
/// The last term is gamma phi(s_t) - phi(s_{t-1}) with phi = -shaping * d (Ng et al. 1999).
/// With gamma = 1 it is potential-based for the undiscounted AST return (it telescopes, and the
/// best episode is unchanged); with gamma < 1 it is not, and it can change which failure is
/// best (docs/AST.md). docs/AST.md also gives the reasons for the defaults.
struct RewardParams {
  /// alpha outranks every failure above every miss: it must exceed the log-likelihood gap
  /// between a likely miss and an unlikely failure, which is some hundreds of nats for an
  /// episode of hundreds of Gaussian steps (about 1.4 nats each); 1e4 leaves a wide margin.
  double alpha = 1e4;
  /// beta orders the misses by how near they came, a unit of distance being worth beta nats;
  /// alpha / beta = 10 as in Koren et al. (1e5 and 1e4), scaled down with alpha.
  double beta = 1e3;
  double shaping = 0.0;  ///< weight of the potential -d; 0: no shaping
  double gamma = 1.0;    ///< discount of the potential; only 1 leaves the best episode unchanged
};

/// The reward of a step that went from distance `distance_before` to `step`'s state;
/// `last` says the episode ends with this step (done, event, or the solver's step cap).
double StepReward(const RewardParams& params, const StepResult& step, double distance_before, bool last);

}  // namespace mldm::ast
