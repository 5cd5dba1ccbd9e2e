# An explicit list of 4 cameras with OpenCV distortion (k1 k2 p1 p2 k3): a small square
# studio, one camera given by its rotation matrix (cam_from_world, row-major), the others
# by a point to look at.
cameras:
  - name: north
    center_mm: [0, 4000, 2000]
    cam_from_world: [-1, 0, 0,  0, 0.24253563, -0.9701425,  0, -0.9701425, -0.24253563]
    width: 1280
    height: 720
    fx: 900.0
    fy: 900.0
    cx: 639.5
    cy: 359.5
    distortion: {model: opencv, k1: -0.12, k2: 0.05, k3: 0.0, p1: 0.0002, p2: 0.0001}
  - name: east
    center_mm: [4000, 0, 2000]
    look_at_mm: [0, 0, 1000]
    width: 1280
    height: 720
    fx: 900.0
    fy: 900.0
    cx: 639.5
    cy: 359.5
    distortion: {model: opencv, k1: -0.12, k2: 0.05, k3: 0.0, p1: 0.0002, p2: 0.0001}
  - name: south
    center_mm: [0, -4000, 2000]
    look_at_mm: [0, 0, 1000]
    width: 1280
    height: 720
    fx: 900.0
    fy: 900.0
    cx: 639.5
    cy: 359.5
    distortion: {model: opencv, k1: -0.12, k2: 0.05, k3: 0.0, p1: 0.0002, p2: 0.0001}
  - name: west
    center_mm: [-4000, 0, 2000]
    look_at_mm: [0, 0, 1000]
    width: 1280
    height: 720
    fx: 900.0
    fy: 900.0
    cx: 639.5
    cy: 359.5
    distortion: {model: opencv, k1: -0.12, k2: 0.05, k3: 0.0, p1: 0.0002, p2: 0.0001}
