# The mover campaign (issue 15): 20 families x 50 seeds = 1000 flights.
# Written by tools/families.py. Shard it: --shard i/N (or --slurm N), then `mavplan bench merge`.
#   build/bin/mavplan bench config/bench/campaign.yaml --out runs/campaign --jobs 1
name: campaign
kind: mission
missions:
  - ../missions/families/crossing_30.yaml
  - ../missions/families/crossing_60.yaml
  - ../missions/families/crossing_90.yaml
  - ../missions/families/crossing_120.yaml
  - ../missions/families/crossing_150.yaml
  - ../missions/families/head_on.yaml
  - ../missions/families/fast_head_on.yaml
  - ../missions/families/overtaking.yaml
  - ../missions/families/fast_crossing.yaml
  - ../missions/families/group.yaml
  - ../missions/families/circling.yaml
  - ../missions/families/zigzag.yaml
  - ../missions/families/walkers.yaml
  - ../missions/families/occluded.yaml
  - ../missions/families/corridor.yaml
  - ../missions/families/mixed.yaml
  - ../missions/families/two_groups.yaml
  - ../missions/families/late_crossing.yaml
  - ../missions/forest.yaml
  - ../missions/long_range.yaml
seeds: {first: 0, count: 50}
speed: 2          # 2x real time (planner time costs 2x simulated time: pessimistic)
timeout_s: 600
