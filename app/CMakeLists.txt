add_executable(mldm-ast main.cpp evaluate.cpp stress.cpp)
# TEMPORARY: RobotSystem is declared but not implemented yet; rendering a robot case says so.
set_source_files_properties(stress.cpp PROPERTIES COMPILE_DEFINITIONS MLDM_ROBOT_SYSTEM_PENDING)
target_link_libraries(mldm-ast PRIVATE mldm::search CLI11::CLI11 TBB::tbb)
