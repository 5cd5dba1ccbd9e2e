# A keypoint-only capture made by `orpose import` (docs/own_data.md): triangulate the
# keypoints, then ceres_refine with the keypoint term and the limb lengths estimated at import.
# No IMUs (B = 0): no orientation term. Give the dataset with --data.
dataset: ../../capture.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate, observations: keypoints}
  - type: ceres_refine
    data_term: keypoint
    observations: keypoints
    keypoint: {weight: 1.0, sigma_px: 4, loss: huber, loss_scale: 2.0}
    limb_length: {weight: 1.0, sigma_mm: 20, loss: none}
outputs: {dir: ../../results/own_keypoints}
