# The planner kinds (planner/registry.h): every file of kinds/, so that a new kind is one new
# file (and one line of registry.cpp's list).
file(GLOB planner_kinds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kinds/*.cpp)
add_library(mldm_planner
  astar.cpp
  controller.cpp
  episode_runner.cpp
  execution.cpp
  frontier.cpp
  global_irm.cpp
  graph_disturbance.cpp
  kinodynamic.cpp
  local_policy.cpp
  mldm.cpp
  planner.cpp
  planner_config.cpp
  planning_cycle.cpp
  registry.cpp
  robot_map.cpp
  stillness.cpp
  watchdogs.cpp
  ${planner_kinds}
)
add_library(mldm::planner ALIAS mldm_planner)
target_link_libraries(mldm_planner PUBLIC mldm::sim PRIVATE NLopt::nlopt)
# C++20 is in the public headers (std::span, defaulted operator==): a consumer gets it from the target.
target_compile_features(mldm_planner PUBLIC cxx_std_20)
set_target_properties(mldm_planner PROPERTIES EXPORT_NAME planner POSITION_INDEPENDENT_CODE ON)

install(TARGETS mldm_planner EXPORT mldm_astTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/planner FILES_MATCHING PATTERN "*.h")
