# Total Capture-like simulation (simulated IMUs): triangulation of the heatmap maxima, then
# ceres_refine with the heatmap term, template limb lengths and the IMU directions
# (docs/refinement.md). Honest protocol: nothing from the ground truth.
# outside: extrapolate continues the blobs cut by the crop border (docs/refinement.md).
dataset: ../../data/tc_like.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate}
  - type: ceres_refine
    data_term: heatmap
    heatmap: {weight: 1.0, sigma: 1.0, floor: 0.001, outside: extrapolate, loss: none}
    limb_length: {weight: 1.0, sigma_mm: 20, loss: none}
    imu_orientation: {weight: 1.0, sigma_deg: 10, loss: cauchy, loss_scale: 2.0}
    ceres: {linear_solver: DENSE_NORMAL_CHOLESKY, trust_region_strategy: LEVENBERG_MARQUARDT,
            max_iterations: 15, function_tolerance: 1.0e-4, parameter_tolerance: 1.0e-6,
            num_threads: 1}
outputs: {dir: ../../results/tc_triangulate_refine}
