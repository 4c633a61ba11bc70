# A user's system as a plugin of the mldm-ast command line, built against the installed package:
#   cmake --install build --prefix /opt/mldm
#   cmake -S examples/plugin -B build-plugin -DCMAKE_PREFIX_PATH=/opt/mldm
#   cmake --build build-plugin
#   /opt/mldm/bin/mldm-ast stress --plugin build-plugin/libring_walk.so --system ring_walk --steps 30000 --out found
cmake_minimum_required(VERSION 3.25)
project(ring_walk_plugin LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(mldm_ast 0.1 REQUIRED)

# A MODULE library: loaded with dlopen, never linked against. It links mldm::ast alone (built
# position-independent, so that it can go into a shared library).
add_library(ring_walk MODULE ring_walk.cpp)
target_link_libraries(ring_walk PRIVATE mldm::ast)
# Only the two entry points need to be seen by mldm-ast: the plugin's own code is hidden, and so
# is the code it links from the package's static libraries (--exclude-libs).
set_target_properties(ring_walk PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_options(ring_walk PRIVATE -Wl,--exclude-libs,ALL)
target_compile_options(ring_walk PRIVATE -Wall -Wextra -ffp-contract=off)
