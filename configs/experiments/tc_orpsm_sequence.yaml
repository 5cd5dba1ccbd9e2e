# Total Capture-like simulation (simulated IMUs): orpsm per frame, then sequence_refine: each
# clip in one problem with the keypoint, limb-length and IMU terms and an acceleration prior,
# SPARSE_NORMAL_CHOLESKY through SuiteSparse (docs/refinement.md). The prior is per second:
# σ_a = 144000 mm/s² is the former 10 mm/frame² at the 120 Hz that tc_like's frame numbers
# count (rows are every 5th source frame). It needs the dataset's frame rate (a dataset
# without one: --set frame_rate_hz=120).
dataset: ../../data/tc_like.h5
frames: {start: 0, count: -1, step: 1}
bone_lengths: dataset
# For datasets without their own rates (tc_like.h5 written before they were stored): the rate
# of the frame numbers, 120 Hz CMU sources (rows every 5th frame).
frame_rate_hz: 120
fusion: {type: none}
pipeline:
  - {type: triangulate}
  - {type: orpsm, grid_size_mm: 2000, bins: 16, limb_tolerance_mm: 150, recursive_levels: 10, recursive_bins: 2}
  - type: sequence_refine
    keypoint: {weight: 1.0, sigma_px: 4.0, loss: huber, loss_scale: 2.0}
    limb_length: {weight: 1.0, sigma_mm: 20, loss: none, estimate: false, template_sigma_mm: 30}
    imu_orientation: {weight: 1.0, sigma_deg: 10, loss: cauchy, loss_scale: 2.0}
    temporal: {model: acceleration, weight: 1.0, sigma_mm_per_s2: 144000, loss: none}
    imu_offset: {enabled: false, prior_sigma_deg: 5}
    ceres: {linear_solver: SPARSE_NORMAL_CHOLESKY, sparse_linear_algebra_library: SUITE_SPARSE,
            trust_region_strategy: LEVENBERG_MARQUARDT, max_iterations: 50, num_threads: 1}
outputs: {dir: ../../results/tc_orpsm_sequence}
