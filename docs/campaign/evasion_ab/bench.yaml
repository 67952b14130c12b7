# A/B of the evasion's plain-body pass: the families where movers come closest, lock-step.
name: evasion_ab
kind: mission
missions:
  - ../../../config/missions/families/mixed.yaml
  - ../../../config/missions/families/walkers.yaml
  - ../../../config/missions/families/occluded.yaml
  - ../../../config/missions/families/corridor.yaml
  - ../../../config/missions/families/two_groups.yaml
  - ../../../config/missions/families/fast_head_on.yaml
  - ../../../config/missions/families/fast_crossing.yaml
  - ../../../config/missions/families/overtaking.yaml
seeds: {first: 0, count: 50}
lock_step: true
timeout_s: 600
