# A user's own system stress-tested with the installed mldm_ast package:
#   cmake --install build --prefix /opt/mldm
#   cmake -S examples/custom_simulation -B build-example -DCMAKE_PREFIX_PATH=/opt/mldm
#   cmake --build build-example && build-example/custom_simulation
cmake_minimum_required(VERSION 3.25)
project(custom_simulation LANGUAGES CXX)

# No C++ standard is set here: the imported targets carry the one they need (C++20), so a
# project whose default is older still compiles the headers (install.custom_simulation checks it).
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(mldm_ast 0.1 REQUIRED)

add_executable(custom_simulation main.cpp)
target_link_libraries(custom_simulation PRIVATE mldm::ast)
# A simulation must be bit-for-bit repeatable: no fused multiply-add contraction, which
# would let the compiler round differently from one build to the next.
target_compile_options(custom_simulation PRIVATE -Wall -Wextra -ffp-contract=off)
