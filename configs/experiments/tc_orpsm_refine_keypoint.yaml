# Total Capture-like simulation (simulated IMUs): orpsm, then ceres_refine with the keypoint
# term (reprojection error to each heatmap's sub-pixel maximum, weighted by its value) instead
# of the heatmap term: the alternative researchers compare against (docs/refinement.md).
dataset: ../../data/tc_like.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate}
  - {type: orpsm, grid_size_mm: 2000, bins: 16, limb_tolerance_mm: 150, recursive_levels: 10, recursive_bins: 2}
  - type: ceres_refine
    data_term: keypoint
    keypoint: {weight: 1.0, sigma_px: 4.0, loss: huber, loss_scale: 2.0}
    limb_length: {weight: 1.0, sigma_mm: 20, loss: none}
    imu_orientation: {weight: 1.0, sigma_deg: 10, loss: cauchy, loss_scale: 2.0}
    ceres: {linear_solver: DENSE_NORMAL_CHOLESKY, trust_region_strategy: LEVENBERG_MARQUARDT,
            max_iterations: 15, function_tolerance: 1.0e-4, parameter_tolerance: 1.0e-6,
            num_threads: 1}
outputs: {dir: ../../results/tc_orpsm_refine_keypoint}
