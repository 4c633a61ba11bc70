add_library(mldm_planner
  astar.cpp
  controller.cpp
  episode_runner.cpp
  frontier.cpp
  global_irm.cpp
  kinodynamic.cpp
  local_policy.cpp
  mldm.cpp
  planner.cpp
  robot_map.cpp
)
add_library(mldm::planner ALIAS mldm_planner)
target_link_libraries(mldm_planner PUBLIC mldm::sim PRIVATE NLopt::nlopt)
set_target_properties(mldm_planner PROPERTIES POSITION_INDEPENDENT_CODE ON)
