# Campaigns, case store and estimators (issues 5 and 6); an interface target until then,
# installed already so that users can link it.
add_library(mldm_search INTERFACE)
add_library(mldm::search ALIAS mldm_search)
target_link_libraries(mldm_search INTERFACE mldm::ast mldm::planner TBB::tbb)
set_target_properties(mldm_search PROPERTIES EXPORT_NAME search)

install(TARGETS mldm_search EXPORT mldm_astTargets)
