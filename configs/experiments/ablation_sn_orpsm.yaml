# Ablation run: SN + ORPSM (Table 2 row 3).
# Run by scripts/ablation.py on the simulator's Total Capture-like data (docs/orn.md).
dataset: ../../data/tc_like.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate}
  - {type: orpsm}
outputs: {dir: ../../results/ablation/sn_orpsm}
