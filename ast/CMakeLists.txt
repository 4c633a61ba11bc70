# Adaptive stress testing and failure-probability estimation, generic: it knows nothing of
# robots, and builds only on the robot-free part of sim/ (random streams, input errors, the
# parameter registry, statistics) and TBB (the estimators' threads).
add_library(mldm_ast
  cem.cpp
  cross_entropy.cpp
  disturbance.cpp
  estimate.cpp
  estimation.cpp
  exact_systems.cpp
  importance_sampling.cpp
  monte_carlo.cpp
  splitting.cpp
  mcts.cpp
  progress.cpp
  random_search.cpp
  reward.cpp
  simulation.cpp
  solver.cpp
  trace.cpp
  walk1d.cpp
)
add_library(mldm::ast ALIAS mldm_ast)
target_link_libraries(mldm_ast PUBLIC mldm::base PRIVATE TBB::tbb)
# C++20 is in the public headers (std::span, defaulted operator==): a consumer gets it from the target.
target_compile_features(mldm_ast PUBLIC cxx_std_20)
set_target_properties(mldm_ast PROPERTIES EXPORT_NAME ast POSITION_INDEPENDENT_CODE ON)

install(TARGETS mldm_ast EXPORT mldm_astTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ast FILES_MATCHING PATTERN "*.h")
