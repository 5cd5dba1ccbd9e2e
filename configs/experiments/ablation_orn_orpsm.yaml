# Ablation run: ORN + ORPSM (Table 2 row 4, from the orpsm stage) and ORN + ORPSM -> ceres_refine.
# Run by scripts/ablation.py on the simulator's Total Capture-like data (docs/orn.md).
dataset: ../../data/tc_like.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: orn_cross_view, lambda: 0.5, depth_samples: 200, depth_range_mm: [100, 10000]}
pipeline:
  - {type: triangulate}
  - {type: orpsm}
  - {type: ceres_refine}
outputs: {dir: ../../results/ablation/orn_orpsm}
