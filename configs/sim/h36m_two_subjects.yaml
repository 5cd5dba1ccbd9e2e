# Human3.6M's test protocol (subjects S9 + S11) in one dataset: each subject has its own
# calibration (configs/rigs/h36m_s9.yaml, h36m_s11.yaml: the same four cameras, centres a few
# cm and directions about a degree apart, as real Human3.6M subjects' calibrations differ),
# and each sequence names its rig. Otherwise as h36m_like.yaml: the h36m17 skeleton, ideal
# IMUs, the SN detector defaults, real CMU clips of ../shared/data/mocap every 10th frame
# — S11's soccer clip every 5th: rows 1/12 s and 1/24 s apart, each sequence stores its 120 Hz
# frame numbering's rate.
#   orpose synth --config configs/sim/h36m_two_subjects.yaml --out h36m_two_subjects.h5
#   orpose run --config configs/experiments/h36m_two_subjects.yaml
seed: 20200616
skeleton: h36m17
threads: 2
rigs:
  - {name: S9, file: ../rigs/h36m_s9.yaml, cameras: [c1, c2, c3, c4]}
  - {name: S11, file: ../rigs/h36m_s11.yaml, cameras: [c1, c2, c3, c4]}
crop: {half_width_mm: 1000, below_mm: 900, above_mm: 1100, crop_size: 256, heatmap_size: 64}
motion:
  subsample: 10
  recenter: true
  joint_maps:
    cmu_table:
      root: Hips
      rhip: RightUpLeg
      rkne: RightLeg
      rank: RightFoot
      lhip: LeftUpLeg
      lkne: LeftLeg
      lank: LeftFoot
      belly: Spine
      neck: Spine1
      nose: Head
      head: HeadTop_End
      lsho: LeftArm
      lelb: LeftForeArm
      lwri: LeftHand
      rsho: RightArm
      relb: RightForeArm
      rwri: RightHand
    cmu_bvh:
      root: Hips
      rhip: RightHip
      rkne: RightKnee
      rank: RightAnkle
      lhip: LeftHip
      lkne: LeftKnee
      lank: LeftAnkle
      belly: Chest
      neck: Chest2
      nose: Head
      head: Head_End
      lsho: LeftShoulder
      lelb: LeftElbow
      lwri: LeftWrist
      rsho: RightShoulder
      relb: RightElbow
      rwri: RightWrist
  # use: test (written), train (only for the bone-length template), both.
  sources:
    - {rig: S9, subject: S9, action: walking, name: S9_walking, format: table, path: $SHARED_DATA/mocap/cmu_walking_train1.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table}
    - {rig: S9, subject: S9, action: basketball, name: S9_basketball, format: table, path: $SHARED_DATA/mocap/cmu_basketball_train1.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table}
    - {rig: S9, subject: S9, action: directing_traffic, name: S9_directing_traffic, format: table, path: $SHARED_DATA/mocap/cmu_directing_traffic_train4.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, end_frame: 1800}
    - {rig: S11, subject: S11, action: running, name: S11_running, format: table, path: $SHARED_DATA/mocap/cmu_running_train2.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table}
    - {rig: S11, subject: S11, action: soccer, name: S11_soccer, format: table, path: $SHARED_DATA/mocap/cmu_soccer_train1.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, subsample: 5}
    - {rig: S11, subject: S11, action: start_walk_stop, name: S11_start_walk_stop, format: bvh, path: $SHARED_DATA/mocap/cmu_131_01_walk.bvh, units: m, up_axis: y, joint_map: cmu_bvh}
    # Training subset: the bone-length template comes from these (not written).
    - {rig: S9, format: table, path: $SHARED_DATA/mocap/cmu_jumping_train3.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, subject: cmu, action: jumping, use: train}
    - {rig: S11, format: bvh, path: $SHARED_DATA/mocap/cmu_131_02_walk.bvh, units: m, up_axis: y, joint_map: cmu_bvh, subject: cmu131, action: start_walk_stop, use: train}
detector:
  mode: sn
imu:
  mode: ideal
