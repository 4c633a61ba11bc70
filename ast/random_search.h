/// @file
/// Random search (Monte Carlo), the baseline: whole episodes from the start, with random seed
/// actions, sampled from the nominal distribution.
#pragma once

#include "ast/simulation.h"
#include "ast/solver.h"

namespace mldm::ast {

/// Runs random search on `sim` within `config`'s budget: each iteration is one episode from the
/// state after Reset(config.reset_seed), with seed actions drawn from `config.seed`'s stream,
/// to its end (done, an event or max_steps).
SolverResult RunRandomSearch(Simulation& sim, const SolverConfig& config);

}  // namespace mldm::ast
