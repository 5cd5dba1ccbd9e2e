# A Total Capture-like studio: 8 HD cameras on a ring about 5.4 m from the centre of the
# capture volume, about 2.3 m high, each looking at the middle of the volume (1 m above the
# floor centre). Azimuths and heights are slightly irregular, as in a real studio.
# The paper uses cameras 1, 3, 5 and 7.
ring:
  count: 8
  radius_mm: 5400
  height_mm: 2300
  azimuths_deg: [0, 46, 89, 137, 181, 224, 271, 316]
  heights_mm: [2310, 2260, 2350, 2280, 2320, 2250, 2340, 2290]
  look_at_mm: [0, 0, 1000]
  name_prefix: cam
  width: 1920
  height: 1080
  fx: 1285.0
  fy: 1285.0
  cx: 959.5
  cy: 539.5
  distortion: {model: opencv, k1: -0.05, k2: 0.01, k3: 0.0, p1: 0.0004, p2: -0.0003}
default_cameras: [cam1, cam3, cam5, cam7]
