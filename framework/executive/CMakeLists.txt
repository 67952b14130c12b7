# The replanning executive: trajectory estimator, command generation, the five threads, and
# missions (YAML -> drone + map + perception + planner -> run -> results).
find_package(Threads REQUIRED)
add_library(mavplan_executive SHARED
  trajectory_estimator.cpp
  command_generator.cpp
  executive.cpp
  safety.cpp
  speed_cap.cpp
  speed_profile.cpp
  space_time.cpp
  retreat.cpp
  mover_mask.cpp
  state_machine.cpp
  replan_tracker.cpp
  replanner.cpp
  motion_tracker.cpp
  predicted_obstacles.cpp
  prediction_score.cpp
  evasion.cpp
  mission.cpp
  mission_settings.cpp
  mission_output.cpp
  record_csv.cpp
  flight_record.cpp
)
add_library(mavplan::executive ALIAS mavplan_executive)
target_link_libraries(mavplan_executive PUBLIC mavplan_framework mavplan_perception
  PRIVATE Threads::Threads nlohmann_json::nlohmann_json)
