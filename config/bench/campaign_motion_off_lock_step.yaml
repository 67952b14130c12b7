# The motion-off campaign in lock-step (replayable): 20 families x 50 seeds = 1000 flights.
# Written by tools/families.py. Shard it: --shard i/N (or --slurm N), then `mavplan bench merge`.
#   build/bin/mavplan bench config/bench/campaign_motion_off_lock_step.yaml --out runs/campaign_motion_off_lock_step --jobs 2
name: campaign_motion_off_lock_step
kind: mission
missions:
  - ../missions/families/motion_off/crossing_30.yaml
  - ../missions/families/motion_off/crossing_60.yaml
  - ../missions/families/motion_off/crossing_90.yaml
  - ../missions/families/motion_off/crossing_120.yaml
  - ../missions/families/motion_off/crossing_150.yaml
  - ../missions/families/motion_off/head_on.yaml
  - ../missions/families/motion_off/fast_head_on.yaml
  - ../missions/families/motion_off/overtaking.yaml
  - ../missions/families/motion_off/fast_crossing.yaml
  - ../missions/families/motion_off/group.yaml
  - ../missions/families/motion_off/circling.yaml
  - ../missions/families/motion_off/zigzag.yaml
  - ../missions/families/motion_off/walkers.yaml
  - ../missions/families/motion_off/occluded.yaml
  - ../missions/families/motion_off/corridor.yaml
  - ../missions/families/motion_off/mixed.yaml
  - ../missions/families/motion_off/two_groups.yaml
  - ../missions/families/motion_off/late_crossing.yaml
  - ../missions/families/motion_off/forest.yaml
  - ../missions/families/motion_off/long_range.yaml
seeds: {first: 0, count: 50}
lock_step: true   # replayable flights on simulated time, as fast as the machine allows: the
                  # safety figures (latencies only mean something in the real-time campaign)
timeout_s: 600
