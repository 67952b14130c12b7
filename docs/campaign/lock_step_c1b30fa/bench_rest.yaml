# The mover campaign in lock-step (replayable): 20 families x 50 seeds = 1000 flights.
# Written by tools/families.py. Shard it: --shard i/N (or --slurm N), then `mavplan bench merge`.
#   build/bin/mavplan bench config/bench/campaign_lock_step.yaml --out runs/campaign_lock_step --jobs 2
name: campaign_lock_step_rest
kind: mission
missions:
  - ../../../config/missions/families/crossing_30.yaml
  - ../../../config/missions/families/crossing_60.yaml
  - ../../../config/missions/families/crossing_90.yaml
  - ../../../config/missions/families/crossing_120.yaml
  - ../../../config/missions/families/crossing_150.yaml
  - ../../../config/missions/families/head_on.yaml
  - ../../../config/missions/families/group.yaml
  - ../../../config/missions/families/circling.yaml
  - ../../../config/missions/families/zigzag.yaml
  - ../../../config/missions/families/late_crossing.yaml
  - ../../../config/missions/forest.yaml
  - ../../../config/missions/long_range.yaml
seeds: {first: 0, count: 50}
lock_step: true   # replayable flights on simulated time, as fast as the machine allows: the
                  # safety figures (latencies only mean something in the real-time campaign)
timeout_s: 600
