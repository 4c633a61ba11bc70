# Adaptive stress testing (issue 4). Until its sources land this is an interface target that
# carries the layering (ast depends on planner), so that users and the command link it now.
add_library(mldm_ast INTERFACE)
add_library(mldm::ast ALIAS mldm_ast)
target_link_libraries(mldm_ast INTERFACE mldm::planner)
