# Total Capture-like simulation: ORN + ORPSM as the authors' code runs them. ORN samples the
# nearest heatmap pixel (grid_sample mode='nearest', align_corners=True) over their depths,
# torch.logspace(2.7, 3.9, 100) mm (docs/orn.md, "The authors' sampling and depths"); orpsm
# as in tc_orpsm_authors.yaml (grid around the ground-truth root, each frame's true limb
# lengths, their orientation term).
dataset: ../../data/tc_like.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: orn_cross_view, lambda: 0.5, sampling: nearest, depths: authors}
pipeline:
  - {type: triangulate}
  - {type: orpsm, root: ground_truth, limb_lengths: ground_truth, orientation_potential: reference}
outputs: {dir: ../../results/tc_orn_orpsm_authors}
