# Total Capture-like simulation (simulated IMUs): orpsm as the authors' code runs it: grid
# around the ground-truth root, each frame's true limb lengths, and their orientation term
# (the raw cosine multiplied into the limb mask, max-product on signed values; docs/psm.md).
dataset: ../../data/tc_like.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate}
  - {type: orpsm, root: ground_truth, limb_lengths: ground_truth, orientation_potential: reference}
outputs: {dir: ../../results/tc_orpsm_authors}
