# Campaigns, case store and estimators (issues 5 and 6); an interface target until then.
add_library(mldm_search INTERFACE)
add_library(mldm::search ALIAS mldm_search)
target_link_libraries(mldm_search INTERFACE mldm::ast mldm::planner TBB::tbb)
