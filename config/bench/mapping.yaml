# The mapping benchmark: `mavplan bench config/bench/mapping.yaml --out docs/bench/mapping --jobs 1`
# (or in one process: `mavplan_map_bench config/bench/mapping.yaml docs/bench/mapping`).
# Every backend gets the same scans through the same crop + downsample, side by side in each
# run; ratios are taken within a run, then the median over runs. The first backend is the
# reference for the ratios. A unit of work (one process, one --shard slice) is one run of one
# scan source with every backend; timing runs use --jobs 1 (units would compete for cores).
kind: mapping
description: per-scan insertion and per-query cost of the map backends at 5 m range, 0.2 m voxels
runs: 5
queries: 20000          # per query type, backend and run (random points in the 5 m sphere)
query_batch: 32         # each timing sample is the mean over this many queries
query_radius_m: 0.3     # isFree / isSegmentFree body: a 0.3 m sphere
segment_length_m: 1.0
timeout_s: 600          # wall time of one unit's process before it is killed (recorded as failed)
scans:
  real:                 # liboctomap-dev's real scan (88,206 points), from several sensor poses
    file: /usr/share/doc/liboctomap-dev/examples/data/scan.dat.bz2
    poses: 20
  vlp16:                # generated VLP-16-like scans (16 rings, -15..+15 deg, 0.2 deg azimuth)
    count: 40
perception:             # the cloud pipeline's crop + downsample, nothing else
  merge_scans: 1
  obs_avoid_distance_m: 5.0
  min_range_m: 0.3
  resolution_m: 0.2
  ground: {method: none}
backends:
  - {name: rtree, type: mavplan::RTreeMap, params: {resolution_m: 0.2}}
  - {name: rtree_incremental, type: mavplan::RTreeMap, params: {resolution_m: 0.2, bulk_load: false}}
  - {name: ringbuffer, type: mavplan::RingBufferMap, params: {resolution_m: 0.2, size_voxels: 64}}
  - {name: octomap, type: mavplan::OctoMapMap, params: {resolution_m: 0.2}}
  # OctoMap as it is usually fed (and as the paper's baseline): the raw scan in the world frame,
  # its own 5 m max range and discretisation, no pipeline.
  - {name: octomap_raw, type: mavplan::OctoMapMap, input: raw, params: {resolution_m: 0.2, max_range_m: 5.0}}
