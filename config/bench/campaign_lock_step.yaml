# The mover campaign in lock-step (replayable): 20 families x 50 seeds = 1000 flights.
# Written by tools/families.py. Shard it: --shard i/N (or --slurm N), then `mavplan bench merge`.
#   build/bin/mavplan bench config/bench/campaign_lock_step.yaml --out runs/campaign_lock_step --jobs 2
name: campaign_lock_step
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
lock_step: true   # replayable flights on simulated time, as fast as the machine allows: the
                  # safety figures (latencies only mean something in the real-time campaign)
timeout_s: 600
