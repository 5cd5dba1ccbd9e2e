# A Total Capture-like benchmark from the CMU clips in ../shared/data/mocap (see its
# README): the 8-camera ring, cameras 1, 3, 5, 7, the calibrated SN detector model (the code
# defaults, docs/simulator.md) and Xsens-like IMU noise.
#   orpose synth --config configs/sim/totalcapture_like.yaml --out totalcapture_like.h5
# The 120 Hz clips are kept every 5th frame (24 Hz): about 2000 frames.
seed: 20200614
skeleton: totalcapture16
threads: 2
rig:
  file: ../rigs/totalcapture_ring.yaml
  cameras: [cam1, cam3, cam5, cam7]
crop: {mode: root_box, half_width_mm: 1000, below_mm: 900, above_mm: 1100, crop_size: 256, heatmap_size: 64}
motion:
  subsample: 5
  recenter: true
  joint_maps:
    # The tables' CMU joint names (README) to totalcapture16. nose = the middle of the head.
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
      nose: [Head, HeadTop_End]
      lsho: LeftArm
      lelb: LeftForeArm
      lwri: LeftHand
      rsho: RightArm
      relb: RightForeArm
      rwri: RightHand
    # The BVH files' names (cgspeed release); end sites are "<parent>_End".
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
      nose: [Head, Head_End]
      lsho: LeftShoulder
      lelb: LeftElbow
      lwri: LeftWrist
      rsho: RightShoulder
      relb: RightElbow
      rwri: RightWrist
  # use: test (written), train (only for the bone-length template), both.
  sources:
    - {format: table, path: $SHARED_DATA/mocap/cmu_walking_train1.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, subject: cmu, action: walking}
    - {format: table, path: $SHARED_DATA/mocap/cmu_running_train2.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, subject: cmu, action: running}
    - {format: table, path: $SHARED_DATA/mocap/cmu_basketball_train1.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, subject: cmu, action: basketball}
    - {format: table, path: $SHARED_DATA/mocap/cmu_basketball_signal_train1.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, subject: cmu, action: basketball_signal}
    - {format: table, path: $SHARED_DATA/mocap/cmu_directing_traffic_train4.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, subject: cmu, action: directing_traffic}
    - {format: table, path: $SHARED_DATA/mocap/cmu_soccer_train1.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, subject: cmu, action: soccer}
    - {format: bvh, path: $SHARED_DATA/mocap/cmu_131_01_walk.bvh, units: m, up_axis: y, joint_map: cmu_bvh, subject: cmu131, action: start_walk_stop}
    # Training subset: the bone-length template comes from these (not written).
    - {format: table, path: $SHARED_DATA/mocap/cmu_jumping_train3.tsv, fps: 120, units: mm, up_axis: z, joint_map: cmu_table, subject: cmu, action: jumping, use: train}
    - {format: bvh, path: $SHARED_DATA/mocap/cmu_131_02_walk.bvh, units: m, up_axis: y, joint_map: cmu_bvh, subject: cmu131, action: start_walk_stop, use: train}
detector:
  mode: sn
imu:
  mode: noisy
