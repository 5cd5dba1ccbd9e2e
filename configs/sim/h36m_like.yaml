# A Human3.6M-like benchmark for the paper's H36M protocol: the h36m17 skeleton, the 4-camera
# Human3.6M-like rig (its own distortion model), ideal IMUs (virtual limb orientations from the
# ground truth), the SN detector defaults calibrated on totalcapture_like (the paper gives no
# SN PCKh table for Human3.6M), and the CMU clips of ../shared/data/mocap every 10th frame.
#   orpose synth --config configs/sim/h36m_like.yaml --out h36m_like.h5
seed: 20200615
skeleton: h36m17
threads: 2
rig:
  file: ../rigs/h36m_like.yaml
  cameras: [c1, c2, c3, c4]
crop: {mode: joints, margin: 0.15, crop_size: 256, heatmap_size: 64}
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
  mode: ideal
