add_library(mldm_sim
  config.cpp
  coverage.cpp
  episode.cpp
  episode_log.cpp
  generators.cpp
  geometry.cpp
  input.cpp
  params.cpp
  ray_grid.cpp
  chart.cpp
  render.cpp
  rng.cpp
  scenario.cpp
  stats.cpp
  terrain.cpp
  terrain_belief.cpp
  world.cpp
)
add_library(mldm::sim ALIAS mldm_sim)
target_include_directories(mldm_sim PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mldm_sim
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE box2d::box2d PkgConfig::CAIRO)
set_target_properties(mldm_sim PROPERTIES OUTPUT_NAME mldm_sim POSITION_INDEPENDENT_CODE ON)
