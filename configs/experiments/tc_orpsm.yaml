# Total Capture-like simulation (simulated IMUs): orpsm,
# honest protocol: grid around the triangulated root, limb lengths from the dataset's template.
# triangulate runs first: a frame where orpsm finds no feasible pose keeps its triangulation
# (counted in failed_frames). Options at the paper's settings (docs/psm.md).
dataset: ../../data/tc_like.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate}
  - {type: orpsm, grid_size_mm: 2000, bins: 16, limb_tolerance_mm: 150, recursive_levels: 10, recursive_bins: 2}
outputs: {dir: ../../results/tc_orpsm}
