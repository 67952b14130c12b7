#pragma once
// Internal: a throwaway 3-D unit-cube space with every state valid, for making planner
// instances before any query exists (validating configured parameters, describing plugins).
#include <ompl/base/SpaceInformation.h>

namespace mavplan {

ompl::base::SpaceInformationPtr makeProbeSpace();

}  // namespace mavplan
