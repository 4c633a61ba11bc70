/// @file
/// Pictures of cases: a robot case replayed with recording on and drawn as an episode
/// (sim::Render), a walk1d case as its walk against the step with the thresholds. Used by
/// `render CASE` and by campaign reports.
#pragma once

#include <string>

#include "search/case.h"
#include "search/system.h"
#include "sim/render.h"

namespace mldm::search {

/// Replays `c` on `system` (a fresh system of the case's kind, as MakeCaseSystem builds; a robot
/// system is switched to recording) and draws it to `out` (.png or .svg). The title is `name`
/// followed by the failure's kind, time, place and log-likelihood; a robot picture given
/// `options.title` uses it as it is, a walk1d chart puts it in place of `name`.
/// With `fit_episode`, a robot picture shows only the part of the world the episode drove
/// through, with `margin_m` around it (unless options already give a region).
void DrawCase(System& system, const Case& c, const std::string& name, const std::string& out, sim::RenderOptions options = {},
              bool fit_episode = false, double margin_m = 12.0);

}  // namespace mldm::search
