# The robot-free part of sim/: seeds and random streams, input errors and safe file writing,
# the parameter registry, statistics (quantiles, intervals). Its own target so that ast/, which knows nothing of robots, builds
# on it without the world (Box2D, cairo).
add_library(mldm_base
  config.cpp
  input.cpp
  rng.cpp
  stats.cpp
)
add_library(mldm::base ALIAS mldm_base)
target_include_directories(mldm_base PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mldm_base PUBLIC nlohmann_json::nlohmann_json)
# C++20 is in the public headers (std::span, defaulted operator==): a consumer gets it from the target.
target_compile_features(mldm_base PUBLIC cxx_std_20)
set_target_properties(mldm_base PROPERTIES EXPORT_NAME base POSITION_INDEPENDENT_CODE ON)

add_library(mldm_sim
  coverage.cpp
  episode.cpp
  episode_log.cpp
  contours.cpp
  generate_cave.cpp
  generate_maze.cpp
  generate_subway.cpp
  geometry.cpp
  occupancy.cpp
  params.cpp
  ray_grid.cpp
  chart.cpp
  render.cpp
  scenario.cpp
  terrain.cpp
  terrain_belief.cpp
  world.cpp
)
add_library(mldm::sim ALIAS mldm_sim)
target_link_libraries(mldm_sim
  PUBLIC mldm::base
  PRIVATE box2d::box2d PkgConfig::CAIRO PkgConfig::YAMLCPP PkgConfig::PNG)
# C++20 is in the public headers (std::span, defaulted operator==): a consumer gets it from the target.
target_compile_features(mldm_sim PUBLIC cxx_std_20)
set_target_properties(mldm_sim PROPERTIES OUTPUT_NAME mldm_sim EXPORT_NAME sim POSITION_INDEPENDENT_CODE ON)

install(TARGETS mldm_base mldm_sim EXPORT mldm_astTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sim FILES_MATCHING PATTERN "*.h")
