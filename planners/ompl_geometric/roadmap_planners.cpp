// Roadmap, batch and informed-tree planners (the Boost-graph-heavy headers).
#include "ompl_planner.hpp"

#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/prm/SPARS.h>
#include <ompl/geometric/planners/prm/SPARStwo.h>

namespace mavplan::ompl_planners {

void addRoadmapPlanners(std::vector<PluginClass>& classes) {
  namespace og = ompl::geometric;
  classes.push_back(omplPlanner<og::BITstar>(
      "ompl::geometric::BITstar", "Batch informed trees, asymptotically optimal (Gammell et al. 2015)"));
  classes.push_back(omplPlanner<og::ABITstar>(
      "ompl::geometric::ABITstar",
      "Advanced BIT*: inflated, truncated search, asymptotically optimal (Strub & Gammell 2020)"));
  classes.push_back(
      omplPlanner<og::AITstar>("ompl::geometric::AITstar",
                               "Adaptively informed trees, asymptotically optimal (Strub & Gammell 2020)"));
  classes.push_back(omplPlanner<og::FMT>(
      "ompl::geometric::FMT", "FMT*: fast marching tree over one batch of samples (Janson et al. 2015)"));
  classes.push_back(omplPlanner<og::BFMT>(
      "ompl::geometric::BFMT", "Bidirectional FMT* over one batch of samples (Starek et al. 2015)"));
  classes.push_back(omplPlanner<og::PRM>(
      "ompl::geometric::PRM", "Probabilistic roadmap with k nearest neighbours (Kavraki et al. 1996)"));
  classes.push_back(omplPlanner<og::PRMstar>(
      "ompl::geometric::PRMstar", "PRM*: asymptotically optimal roadmap (Karaman & Frazzoli 2011)"));
  classes.push_back(
      omplPlanner<og::LazyPRM>("ompl::geometric::LazyPRM",
                               "PRM collision-checking only along candidate paths (Bohlin & Kavraki 2000)"));
  classes.push_back(omplPlanner<og::LazyPRMstar>("ompl::geometric::LazyPRMstar",
                                                 "Lazy PRM*: asymptotically optimal lazy roadmap"));
  classes.push_back(omplPlanner<og::SPARS>(
      "ompl::geometric::SPARS", "Sparse roadmap spanner, near-optimal (Dobson, Krontiris & Bekris 2012)"));
  classes.push_back(omplPlanner<og::SPARStwo>(
      "ompl::geometric::SPARStwo", "SPARS without the dense graph, near-optimal (Dobson & Bekris 2013)"));
}

}  // namespace mavplan::ompl_planners
