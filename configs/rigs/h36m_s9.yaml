# Human3.6M-like subject S9's calibration: the four cameras of h36m_like.yaml as if
# recalibrated for this subject's sessions. As between real Human3.6M subjects, the
# intrinsics and distortion are the same camera's, while the centres move by 1-3 cm and the
# viewing directions by a few tenths of a degree (S9 vs S11: centres 3-4 cm, directions
# 0.2-0.7 degrees apart; docs/simulator.md). Values of that size, not a copy of Human3.6M's
# calibration.
cameras:
  - name: c1
    center_mm: [-2712, -3592, 1605]
    look_at_mm: [13, -7, 915]
    width: 1000
    height: 1002
    fx: 1145.0
    fy: 1144.0
    cx: 512.5
    cy: 515.5
    distortion: {model: h36m, k1: -0.207, k2: 0.248, k3: -0.003, p1: -0.0009, p2: -0.0014}
  - name: c2
    center_mm: [3510, -2815, 1644]
    look_at_mm: [-10, 10, 884]
    width: 1000
    height: 1000
    fx: 1150.0
    fy: 1149.0
    cx: 508.8
    cy: 508.0
    distortion: {model: h36m, k1: -0.194, k2: 0.240, k3: 0.007, p1: -0.0016, p2: -0.0027}
  - name: c3
    center_mm: [3016, 3312, 1553]
    look_at_mm: [31, 32, 883]
    width: 1000
    height: 1000
    fx: 1149.0
    fy: 1148.0
    cx: 519.8
    cy: 501.4
    distortion: {model: h36m, k1: -0.208, k2: 0.255, k3: -0.002, p1: 0.0015, p2: -0.0008}
  - name: c4
    center_mm: [-3309, 2882, 1608]
    look_at_mm: [-34, -28, 923]
    width: 1000
    height: 1002
    fx: 1145.5
    fy: 1144.8
    cx: 514.9
    cy: 501.9
    distortion: {model: h36m, k1: -0.198, k2: 0.218, k3: -0.009, p1: -0.0005, p2: -0.0018}
default_cameras: [c1, c2, c3, c4]
