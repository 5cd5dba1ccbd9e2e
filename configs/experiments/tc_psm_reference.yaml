# Total Capture-like simulation (simulated IMUs): psm,
# reference protocol (the authors' code): grid around the ground-truth root, each frame's true limb lengths.
# psm ignores the IMUs; this file exists so that every table row has its config.
# triangulate runs first: a frame where psm finds no feasible pose keeps its triangulation
# (counted in failed_frames). Options at the paper's settings (docs/psm.md).
dataset: ../../data/tc_like.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate}
  - {type: psm, grid_size_mm: 2000, bins: 16, limb_tolerance_mm: 150, recursive_levels: 10, recursive_bins: 2, root: ground_truth, limb_lengths: ground_truth}
outputs: {dir: ../../results/tc_psm_reference}
