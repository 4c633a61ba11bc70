cmake_minimum_required(VERSION 3.25)
project(mldm_ast VERSION 0.1.0 LANGUAGES CXX)

# mldm-ast: adaptive stress testing of a risk-aware exploration planner.
# One library per top-level folder; dependencies point one way:
#   sim <- planner <- ast <- search <- app (the mldm-ast command)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MLDM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MLDM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MLDM_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
# libFuzzer targets of every reader (test/fuzz, docs/RELIABILITY.md): clang only. Every library is
# then built with coverage instrumentation, AddressSanitizer and UBSan, so use a build of its own
# (`make fuzz` does: build-fuzz).
option(MLDM_FUZZ "Build the libFuzzer targets (clang)" OFF)

# Link-time optimization in optimized builds when the toolchain has it: about 10% off a
# planner episode (docs/PERFORMANCE.md), and the results are bit for bit the same.
include(CheckIPOSupported)
check_ipo_supported(RESULT MLDM_IPO_SUPPORTED OUTPUT MLDM_IPO_MESSAGE LANGUAGES CXX)
option(MLDM_LTO "Build with link-time optimization (Release and RelWithDebInfo)" ${MLDM_IPO_SUPPORTED})
if(MLDM_LTO AND NOT MLDM_SANITIZE AND CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()

# Bit-for-bit determinism: no fused multiply-add contraction, no fast-math (docs/RELIABILITY.md;
# the test build.determinism_flags checks every compile command for it).
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -ffp-contract=off)
if(MLDM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MLDM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MLDM_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(box2d REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
# Open MPI is optional: with it, `mpirun -np N mldm-ast search ...` shares a campaign's trees
# across processes (docs/SEARCH.md); without it the command runs in one process. Only MPI's C
# API is used (from C++, without the deprecated C++ bindings).
option(MLDM_MPI "Build mldm-ast with MPI when it is found" ON)
if(MLDM_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
set(MLDM_WITH_MPI OFF)
if(MLDM_MPI AND MPI_CXX_FOUND)
  set(MLDM_WITH_MPI ON)
  message(STATUS "mldm-ast: with MPI ${MPI_CXX_VERSION} (mpirun -np N mldm-ast search ...)")
else()
  message(STATUS "mldm-ast: without MPI (install libopenmpi-dev for mpirun)")
endif()

include(GNUInstallDirs)
add_subdirectory(sim)
add_subdirectory(planner)
add_subdirectory(ast)
add_subdirectory(search)
add_subdirectory(app)

# `cmake --install` gives headers, static libraries and a CMake package: find_package(mldm_ast)
# then provides mldm::base, mldm::sim, mldm::planner, mldm::ast and mldm::search.
include(CMakePackageConfigHelpers)
set(MLDM_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mldm_ast)
install(EXPORT mldm_astTargets NAMESPACE mldm:: DESTINATION ${MLDM_PACKAGE_DIR})
configure_package_config_file(cmake/mldm_astConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/mldm_astConfig.cmake
  INSTALL_DESTINATION ${MLDM_PACKAGE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mldm_astConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mldm_astConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mldm_astConfigVersion.cmake
  DESTINATION ${MLDM_PACKAGE_DIR})

if(MLDM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(test)
endif()
if(MLDM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(MLDM_FUZZ)
  add_subdirectory(test/fuzz)
endif()
