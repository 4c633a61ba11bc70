add_executable(mldm-ast main.cpp common.cpp estimate.cpp evaluate.cpp mpi.cpp regress.cpp search.cpp stress.cpp)
target_link_libraries(mldm-ast PRIVATE mldm::search CLI11::CLI11 TBB::tbb)
# MPI, when found (the top-level CMakeLists.txt): `mpirun -np N mldm-ast search ...`.
if(MLDM_WITH_MPI)
  target_link_libraries(mldm-ast PRIVATE MPI::MPI_CXX)
  target_compile_definitions(mldm-ast PRIVATE MLDM_HAVE_MPI=1)
endif()
# Installed with the libraries, so that a user's plugin (examples/plugin) built against the
# package runs with the mldm-ast of the same package.
install(TARGETS mldm-ast RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
