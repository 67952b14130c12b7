// Density- and projection-guided tree planners. KPIECE, ProjEST, SBL and PDST explore over a
// projection of the state space; they use the space's default projection, which
// RealVectorStateSpace registers.
//
// Not offered: SST. OMPL's geometric SST extends by random propagation (sampleUniformNear
// around a tree node), never towards a sample, so it cannot reach a point goal exactly; with
// the framework's point goals it only ever returns approximate paths (it needs a goal
// tolerance of about 0.1 m or more).
#include "ompl_planner.hpp"

#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/est/ProjEST.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/pdst/PDST.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/stride/STRIDE.h>

namespace mavplan::ompl_planners {

void addTreePlanners(std::vector<PluginClass>& classes) {
  namespace og = ompl::geometric;
  classes.push_back(omplPlanner<og::EST>("ompl::geometric::EST",
                                         "Expansive space trees; first solution only (Hsu et al. 1999)"));
  classes.push_back(
      omplPlanner<og::BiEST>("ompl::geometric::BiEST",
                             "Bidirectional expansive space trees; first solution only (Hsu et al. 1999)"));
  classes.push_back(omplPlanner<og::ProjEST>(
      "ompl::geometric::ProjEST", "EST with density on a grid over a projection; first solution only"));
  classes.push_back(omplPlanner<og::KPIECE1>(
      "ompl::geometric::KPIECE1",
      "Cell exploration on a projection grid; first solution only (Sucan & Kavraki 2008)"));
  classes.push_back(omplPlanner<og::BKPIECE1>(
      "ompl::geometric::BKPIECE1", "Bidirectional KPIECE; first solution only (Sucan & Kavraki 2008)"));
  classes.push_back(omplPlanner<og::LBKPIECE1>(
      "ompl::geometric::LBKPIECE1",
      "Bidirectional KPIECE with lazy collision checking; first solution only (Sucan & Kavraki 2008)"));
  classes.push_back(omplPlanner<og::SBL>(
      "ompl::geometric::SBL",
      "Bidirectional lazy single-query planner; first solution only (Sanchez & Latombe 2001)"));
  classes.push_back(omplPlanner<og::STRIDE>(
      "ompl::geometric::STRIDE",
      "EST-like with GNAT density estimation; first solution only (Gipson et al. 2013)"));
  classes.push_back(omplPlanner<og::PDST>(
      "ompl::geometric::PDST", "Path-directed subdivision tree; first solution only (Ladd & Kavraki 2005)"));
}

}  // namespace mavplan::ompl_planners
