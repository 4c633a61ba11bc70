add_executable(mldm-ast main.cpp common.cpp evaluate.cpp mpi.cpp search.cpp stress.cpp)
target_link_libraries(mldm-ast PRIVATE mldm::search CLI11::CLI11 TBB::tbb)

# Open MPI is optional: with it, `mpirun -np N mldm-ast search ...` shares a campaign's trees
# across processes (docs/SEARCH.md); without it the command runs in one process.
# Only MPI's C API is used (from C++, without the deprecated C++ bindings).
option(MLDM_MPI "Build mldm-ast with MPI when it is found" ON)
if(MLDM_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MLDM_MPI AND MPI_CXX_FOUND)
  target_link_libraries(mldm-ast PRIVATE MPI::MPI_CXX)
  target_compile_definitions(mldm-ast PRIVATE MLDM_HAVE_MPI=1)
  message(STATUS "mldm-ast: with MPI ${MPI_CXX_VERSION} (mpirun -np N mldm-ast search ...)")
else()
  message(STATUS "mldm-ast: without MPI (install libopenmpi-dev for mpirun)")
endif()
