%YAML:1.0
---;image_width: 1920
imv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1000., 0., 960., 0., 1000., 540., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 91
   cols: 5
   data: [ 100., 200., 5000. ]
