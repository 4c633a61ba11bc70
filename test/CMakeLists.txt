include(GoogleTest)
add_executable(mldm_tests
  sim/coverage_test.cpp
  sim/episode_test.cpp
  sim/generators_test.cpp
  sim/input_test.cpp
  sim/limits_test.cpp
  sim/occupancy_test.cpp
  sim/geometry_test.cpp
  sim/rng_test.cpp
  sim/chart_test.cpp
  sim/scenario_test.cpp
  sim/stats_test.cpp
  sim/terrain_test.cpp
  sim/world_test.cpp
  planner/astar_test.cpp
  planner/conformance_test.cpp
  planner/episode_test.cpp
  planner/controller_test.cpp
  planner/frontier_test.cpp
  planner/global_irm_test.cpp
  planner/kinodynamic_test.cpp
  planner/local_policy_test.cpp
  planner/mldm_test.cpp
  planner/stories_test.cpp
  planner/robot_map_test.cpp
  ast/disturbance_test.cpp
  ast/mcts_test.cpp
  ast/reward_test.cpp
  ast/solver_test.cpp
  ast/trace_test.cpp
  ast/walk1d_test.cpp
  ast/estimate_test.cpp
  search/campaign_test.cpp
  search/case_test.cpp
  search/regression_test.cpp
  search/estimate_checkpoint_test.cpp
  search/plugin_test.cpp
  search/robot_system_test.cpp
)
target_link_libraries(mldm_tests PRIVATE mldm::search GTest::gtest_main GTest::gmock PkgConfig::PNG)
target_compile_definitions(mldm_tests PRIVATE MLDM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# A hang (processes waiting on each other, say) fails in 5 minutes rather than ctest's 25.
gtest_discover_tests(mldm_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_test(NAME build.determinism_flags COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/build/determinism_flags.py
         ${CMAKE_BINARY_DIR}/compile_commands.json ${PROJECT_SOURCE_DIR})
# Every installed header's documentation comments are in Doxygen form (docs/USAGE.md, "The API
# reference"): a `//` comment on a declaration would be left out of the reference.
file(GLOB installed_headers ${PROJECT_SOURCE_DIR}/ast/*.h ${PROJECT_SOURCE_DIR}/sim/*.h ${PROJECT_SOURCE_DIR}/planner/*.h
     ${PROJECT_SOURCE_DIR}/search/*.h)
add_test(NAME build.doc_comments COMMAND python3 ${PROJECT_SOURCE_DIR}/docs/dev/doxygen_comments.py --check ${installed_headers})
add_test(NAME cli.disk_full COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/disk_full_test.sh $<TARGET_FILE:mldm-ast>)
set_tests_properties(cli.disk_full PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME cli.bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input_test.sh $<TARGET_FILE:mldm-ast> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.docs_config COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/docs_config_test.sh $<TARGET_FILE:mldm-ast> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.estimate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/estimate_test.sh $<TARGET_FILE:mldm-ast>)
add_test(NAME cli.evaluate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/evaluate_test.sh $<TARGET_FILE:mldm-ast> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.stress COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/stress_test.sh $<TARGET_FILE:mldm-ast> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.maps COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/maps_test.sh $<TARGET_FILE:mldm-ast> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.viewer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/viewer_test.sh $<TARGET_FILE:mldm-ast> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.regress COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/regress_test.sh $<TARGET_FILE:mldm-ast> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.search COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/search_test.sh $<TARGET_FILE:mldm-ast>)
# 2 MPI ranks on this machine against 1 process (needs mpirun; the build without MPI skips it).
if(MLDM_WITH_MPI AND MPIEXEC_EXECUTABLE)
  add_test(NAME cli.search_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/search_test.sh $<TARGET_FILE:mldm-ast> mpi ${MPIEXEC_EXECUTABLE})
  add_test(NAME cli.estimate_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/estimate_test.sh $<TARGET_FILE:mldm-ast> mpi ${MPIEXEC_EXECUTABLE})
endif()
# Plugins (ast/plugin.h): the example's ring walk, built here too, and the ones a loader must
# refuse. MODULE libraries, loaded by cli.plugin through `mldm-ast --plugin`.
add_library(plugin_ring_walk MODULE ${PROJECT_SOURCE_DIR}/examples/plugin/ring_walk.cpp)
foreach(bad wrong_version registers_nothing not_a_plugin clashing_name bad_keys)
  add_library(plugin_${bad} MODULE plugins/${bad}.cpp)
endforeach()
foreach(p ring_walk wrong_version registers_nothing not_a_plugin clashing_name bad_keys)
  target_link_libraries(plugin_${p} PRIVATE mldm::ast)
  set_target_properties(plugin_${p} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(plugin_${p} PRIVATE -Wl,--exclude-libs,ALL)
endforeach()
target_compile_definitions(mldm_tests PRIVATE MLDM_RING_PLUGIN="$<TARGET_FILE:plugin_ring_walk>")
add_test(NAME cli.plugin COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/plugin_test.sh $<TARGET_FILE:mldm-ast> $<TARGET_FILE_DIR:plugin_ring_walk>)
# The plugins are built with the tests (ctest alone does not build).
add_dependencies(mldm_tests plugin_ring_walk plugin_wrong_version plugin_registers_nothing plugin_not_a_plugin plugin_clashing_name plugin_bad_keys)
add_test(NAME cli.explore_render COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/explore_render_test.sh $<TARGET_FILE:mldm-ast>)

# The regression suite: one test per case file in results/regression/ (docs/REGRESSION.md),
# labelled `regression` (`ctest -L regression` runs them alone). CONFIGURE_DEPENDS: a case added
# with `mldm-ast regress add` is picked up at the next build, without re-running cmake by hand.
file(GLOB regression_cases CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/results/regression/*.json)
set(regression_tests)
foreach(case_file IN LISTS regression_cases)
  get_filename_component(case_name ${case_file} NAME_WE)
  add_test(NAME regression.${case_name} COMMAND $<TARGET_FILE:mldm-ast> regress check ${case_file})
  list(APPEND regression_tests regression.${case_name})
endforeach()
if(regression_tests)
  set_tests_properties(${regression_tests} PROPERTIES LABELS regression TIMEOUT 60)
endif()

# A sanitized build installs sanitized libraries: the example must link the runtime too.
if(MLDM_SANITIZE)
  set(example_flags "-fsanitize=address,undefined -fno-omit-frame-pointer")
endif()
add_test(NAME install.custom_simulation
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_example_test.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CXX_COMPILER} "${example_flags}")

add_test(NAME install.plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/plugin_example_test.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CXX_COMPILER} "${example_flags}")
# Both install the build tree (each into its own prefix), and cmake --install writes the tree's
# install_manifest.txt: one at a time.
set_tests_properties(install.custom_simulation install.plugin PROPERTIES RESOURCE_LOCK cmake_install)

if(MLDM_SANITIZE)
  # Applies to the tests discovered above at ctest time, and to the command-line tests.
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer_env.cmake)
  set_tests_properties(cli.bad_input cli.explore_render cli.docs_config cli.regress cli.search cli.estimate cli.stress cli.evaluate cli.plugin install.custom_simulation install.plugin ${regression_tests} PROPERTIES
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  if(TEST cli.search_mpi)
    # Open MPI leaks from plugins it unloads at MPI_Finalize (frames of "<unknown module>", which
    # no suppression can name), so the MPI tests run without leak checking; address and
    # undefined-behaviour checks stay on, and the same code's leaks are checked by the
    # single-process tests (cli.search, cli.estimate, the unit tests).
    set_tests_properties(cli.search_mpi cli.estimate_mpi PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()
