add_executable(mldm-bench sim_bench.cpp planner_bench.cpp ast_bench.cpp)
target_link_libraries(mldm-bench PRIVATE mldm::search benchmark::benchmark)

# The estimators' coverage study against exact answers (docs/ESTIMATE.md).
add_executable(mldm-estimate-coverage estimate_coverage.cpp)
target_link_libraries(mldm-estimate-coverage PRIVATE mldm::search)

# The search-quality benchmark: every solver on systems with known most likely failures, and the
# robot on the cave (docs/AST.md "Which solver when", docs/PERFORMANCE.md).
add_executable(mldm-search-quality search_quality.cpp)
target_link_libraries(mldm-search-quality PRIVATE mldm::search)
