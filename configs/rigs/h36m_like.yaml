# A Human3.6M-like rig: 4 cameras at the corners of the room with Human3.6M's own
# distortion model (radial k1..k3, tangential as its code applies it). Values are of the
# size of Human3.6M's calibration, not a copy of it.
cameras:
  - name: c1
    center_mm: [-2700, -3600, 1600]
    look_at_mm: [0, 0, 900]
    width: 1000
    height: 1002
    fx: 1145.0
    fy: 1144.0
    cx: 512.5
    cy: 515.5
    distortion: {model: h36m, k1: -0.207, k2: 0.248, k3: -0.003, p1: -0.0009, p2: -0.0014}
  - name: c2
    center_mm: [3500, -2800, 1650]
    look_at_mm: [0, 0, 900]
    width: 1000
    height: 1000
    fx: 1150.0
    fy: 1149.0
    cx: 508.8
    cy: 508.0
    distortion: {model: h36m, k1: -0.194, k2: 0.240, k3: 0.007, p1: -0.0016, p2: -0.0027}
  - name: c3
    center_mm: [3000, 3300, 1550]
    look_at_mm: [0, 0, 900]
    width: 1000
    height: 1000
    fx: 1149.0
    fy: 1148.0
    cx: 519.8
    cy: 501.4
    distortion: {model: h36m, k1: -0.208, k2: 0.255, k3: -0.002, p1: 0.0015, p2: -0.0008}
  - name: c4
    center_mm: [-3300, 2900, 1600]
    look_at_mm: [0, 0, 900]
    width: 1000
    height: 1002
    fx: 1145.5
    fy: 1144.8
    cx: 514.9
    cy: 501.9
    distortion: {model: h36m, k1: -0.198, k2: 0.218, k3: -0.009, p1: -0.0005, p2: -0.0018}
default_cameras: [c1, c2, c3, c4]
