add_executable(mldm-bench sim_bench.cpp planner_bench.cpp ast_bench.cpp)
target_link_libraries(mldm-bench PRIVATE mldm::search benchmark::benchmark)
