// Random search (Monte Carlo), the baseline: whole episodes from the start, with random seed
// actions, sampled from the nominal distribution.
#pragma once

#include "ast/simulation.h"
#include "ast/solver.h"

namespace mldm::ast {

SolverResult RunRandomSearch(Simulation& sim, const SolverConfig& config);

}  // namespace mldm::ast
