#include "planner/registry.h"

#include <algorithm>

namespace mldm::planner {

// The planner kinds, one line each: X(Name) for the PlannerKind NamePlannerKind() that
// planner/kinds/ defines (name_planner.cpp). The order is that of help texts and tables.
#define MLDM_PLANNER_KINDS(X) \
  X(Mldm)                     \
  X(Hcp)                      \
  X(Nbv)                      \
  X(Hfe)

#define MLDM_DECLARE_KIND(Name) PlannerKind Name##PlannerKind();
MLDM_PLANNER_KINDS(MLDM_DECLARE_KIND)
#undef MLDM_DECLARE_KIND

const std::vector<PlannerKind>& PlannerKinds() {
#define MLDM_LIST_KIND(Name) Name##PlannerKind(),
  static const std::vector<PlannerKind> kinds = {MLDM_PLANNER_KINDS(MLDM_LIST_KIND)};
#undef MLDM_LIST_KIND
  return kinds;
}

const PlannerKind* FindPlannerKind(std::string_view name) {
  const auto& kinds = PlannerKinds();
  const auto it = std::find_if(kinds.begin(), kinds.end(), [&](const PlannerKind& k) { return k.name == name; });
  return it == kinds.end() ? nullptr : &*it;
}

std::vector<std::string> PlannerKindNames() {
  std::vector<std::string> names;
  for (const auto& k : PlannerKinds()) names.push_back(k.name);
  return names;
}

std::string PlannerKindList() {
  const std::vector<std::string> names = PlannerKindNames();
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return out;
}

std::string PlannerKindChoices() {
  std::string out;
  for (const auto& name : PlannerKindNames()) out += (out.empty() ? "" : " | ") + name;
  return out;
}

}  // namespace mldm::planner
