# The paper's obstacle-free trajectory following: the five obstacle-free missions, one flight
# each; summary.md's path_cost mean ± std sits beside the paper's 0.45 ± 0.14. Run with:
#   build/bin/mavplan bench config/bench/missions_trajectory_following.yaml \
#       --out docs/bench/missions_trajectory_following
name: missions_trajectory_following
kind: mission
missions:
  - ../missions/square_40m.yaml
  - ../missions/square_low.yaml
  - ../missions/line_x.yaml
  - ../missions/line_diagonal_climb.yaml
  - ../missions/zigzag.yaml
seeds: [0]
speed: 3          # simulated seconds per wall second (fly --speed)
timeout_s: 300    # per flight, wall (mission_s of these missions is <= 200 simulated s)
