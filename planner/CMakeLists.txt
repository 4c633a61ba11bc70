add_library(mldm_planner
  astar.cpp
  controller.cpp
  episode_runner.cpp
  frontier.cpp
  global_irm.cpp
  graph_disturbance.cpp
  kinodynamic.cpp
  local_policy.cpp
  mldm.cpp
  planner.cpp
  robot_map.cpp
)
add_library(mldm::planner ALIAS mldm_planner)
target_link_libraries(mldm_planner PUBLIC mldm::sim PRIVATE NLopt::nlopt)
set_target_properties(mldm_planner PROPERTIES EXPORT_NAME planner POSITION_INDEPENDENT_CODE ON)

install(TARGETS mldm_planner EXPORT mldm_astTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/planner FILES_MATCHING PATTERN "*.h")
