%YAML:1.0
---
# glasses stereo calibration (docs/calibration.md). Camera 1 = left, 2 = right; T in metres.
image_width: 941
image_height: 490
mount_height_m: 1.5000000000000000e+00
mount_tilt_deg: 0.
K1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.4201900000000001e+02, 0., 5.4183600000000001e+02, 0.,
       5.4201900000000001e+02, 2.5519800000000001e+02, 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
K2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.4201900000000001e+02, 0., 5.4183600000000001e+02, 0.,
       5.4201900000000001e+02, 2.5519800000000001e+02, 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -5.9549999999999999e-02, 0., 0. ]
R1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
R2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
P1: !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [ 5.4201900000000001e+02, 0., 5.4183600000000001e+02, 0., 0.,
       5.4201900000000001e+02, 2.5519800000000001e+02, 0., 0., 0., 1.,
       0. ]
P2: !!opencv-matrix
   rows: 3
   cols: 4
   dt: d
   data: [ 5.4201900000000001e+02, 0., 5.4183600000000001e+02,
       -3.2277231450000002e+01, 0., 5.4201900000000001e+02,
       2.5519800000000001e+02, 0., 0., 0., 1., 0. ]
Q: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 1., 0., 0., -5.4183600000000001e+02, 0., 1., 0.,
       -2.5519800000000001e+02, 0., 0., 0., 5.4201900000000001e+02, 0.,
       0., 1.6792611251049536e+01, 0. ]
