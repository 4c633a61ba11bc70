add_executable(mldm-ast main.cpp estimate.cpp evaluate.cpp regress.cpp stress.cpp)
target_link_libraries(mldm-ast PRIVATE mldm::search CLI11::CLI11 TBB::tbb)
