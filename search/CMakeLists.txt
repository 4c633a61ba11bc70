# On top of ast/: the robot under stress (the bridge between planner/ and ast/), case files,
# failure-search campaigns and estimate checkpoints (the estimators themselves are in ast/).
add_library(mldm_search
  campaign.cpp
  campaign_runner.cpp
  case.cpp
  checkpoint.cpp
  cluster.cpp
  collector.cpp
  estimate_checkpoint.cpp
  picture.cpp
  regression.cpp
  report.cpp
  viewer.cpp
  viewer_page.cpp
  robot_spec.cpp
  robot_system.cpp
  plugin.cpp
  system.cpp
  system_factory.cpp
  walk1d_system.cpp
)
add_library(mldm::search ALIAS mldm_search)
target_link_libraries(mldm_search PUBLIC mldm::ast mldm::planner TBB::tbb ${CMAKE_DL_LIBS})
# C++20 is in the public headers (std::span, defaulted operator==): a consumer gets it from the target.
target_compile_features(mldm_search PUBLIC cxx_std_20)
set_target_properties(mldm_search PROPERTIES EXPORT_NAME search POSITION_INDEPENDENT_CODE ON)

install(TARGETS mldm_search EXPORT mldm_astTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/search FILES_MATCHING PATTERN "*.h")
