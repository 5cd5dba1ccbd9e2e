# Total Capture-like simulation (ideal IMUs): triangulation of the heatmap maxima only.
# No protocol choice: triangulate uses neither a grid root nor limb lengths (docs/psm.md).
dataset: ../../data/tc_like_ideal.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate}
outputs: {dir: ../../results/tc_triangulate_ideal}
