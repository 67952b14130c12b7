# The full system: the forest with three moving obstacles crossing the path, 20 seeds (each seed
# moves the simulator's obstacles and noise and seeds the planner). Run with:
#   build/bin/mavplan bench config/bench/missions_forest_moving.yaml \
#       --out docs/bench/missions_forest_moving --jobs 1
# Flights are real-time: keep --jobs at most the number of free cores.
name: missions_forest_moving
kind: mission
missions: [../missions/forest_moving.yaml]
seeds: {first: 0, count: 20}
speed: 2          # 2x real time: planner time costs 2x simulated time, so this is pessimistic;
                  # speed 1 is the paper's setting (twice the wall time)
timeout_s: 600    # per flight, wall (the mission's own mission_s is 300 simulated s)
