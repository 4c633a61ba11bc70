// Small hand-written scenarios for the tests, inline as JSON.
#pragma once

#include <memory>
#include <string>

#include "sim/input.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace mldm::test {

inline sim::ScenarioSpec ParseInline(const std::string& text) {
  return sim::ParseScenario(sim::ParseJsonText(text, "inline.json"), "inline.json");
}

inline std::unique_ptr<sim::World> MakeWorld(const std::string& text, sim::SimParams params = {}) {
  return std::make_unique<sim::World>(ParseInline(text), params);
}

// A 30 m x 30 m empty room, robot in the middle facing +x.
inline const char* kOpenRoom = R"({
  "format": "mldm-ast/scenario@1", "name": "open-room",
  "bounds": {"min": [0, 0], "max": [30, 30]},
  "start": {"x": 15, "y": 15, "theta": 0}
})";

// A 10 m x 8 m room (cells align with the 0.25 m coverage grid).
inline const char* kSmallRoom = R"({
  "format": "mldm-ast/scenario@1", "name": "small-room",
  "bounds": {"min": [0, 0], "max": [10, 8]},
  "start": {"x": 5, "y": 4, "theta": 0}
})";

}  // namespace mldm::test
