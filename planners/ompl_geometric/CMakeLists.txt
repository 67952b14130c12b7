# The stock OMPL geometric planners, one generic wrapper each. Split over three sources so the
# heavy planner headers compile in parallel.
mavplan_add_plugin(mavplan_ompl_planners SOURCES
  manifest.cpp
  rrt_planners.cpp
  tree_planners.cpp
  roadmap_planners.cpp
)
