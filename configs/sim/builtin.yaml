# A small dataset from the built-in procedural motion (walking in a circle with arm swing,
# a reach across the body, a crouch): needs nothing outside the repository. Used by the demo
# and the tests.
#   orpose synth --config configs/sim/builtin.yaml --out builtin.h5
# 8 s at 30 fps kept every 2nd frame: 120 frames.
seed: 7
skeleton: totalcapture16
threads: 2
rig:
  file: ../rigs/totalcapture_ring.yaml
  cameras: [cam1, cam3, cam5, cam7]
# The Total Capture toolbox crop (as the calibration of docs/simulator.md); new configs default
# to `mode: joints` (a detector-style box).
crop: {mode: root_box}
motion:
  subsample: 2
  recenter: false
  joint_maps:
    builtin:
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
  sources:
    - format: builtin
      name: builtin_walk_reach_crouch
      subject: builtin
      action: walk_reach_crouch
      joint_map: builtin
      fps: 30
      walk_seconds: 4
      reach_seconds: 2
      crouch_seconds: 2
      walk_speed_mm_per_s: 1100
      path_radius_mm: 1200
detector:
  mode: sn
imu:
  mode: noisy
