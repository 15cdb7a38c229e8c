%YAML:1.0
---
# Calibration captures: a 9 x 7-square checkerboard (8 x 6 inner corners, 60 mm squares, white border) at 24
# poses, one per frame, spread over the whole field of view (near its corners too: a board kept at the
# centre leaves the principal point and the distortion poorly determined), in front of a distant grey wall. Dark squares reflect little at 850 nm, so the board
# shows in the ToF amplitude image as in the colour images. The board frame: origin at the board centre,
# x along the columns, y along the rows, z = 0 on the board.
name: checkerboard
rig: ../rigs/tricam.yaml
frames: 24
fps: 5
seed: 3
light:
   direction: [ 0.2, -0.5, -1. ]
   ambient: 0.45
   diffuse: 0.6
tof:
   integration_ms: 5.
ccd:
   noise_sigma: 1.
objects:
   -
      name: wall
      type: plane
      size: [ 8., 6. ]
      position: [ 0., 0., 3.5 ]
      material:
         color: [ 0.45, 0.45, 0.45 ]
         nir: 0.4
   -
      name: board
      type: plane
      size: [ 0.6, 0.466667 ]
      material:
         color: [ 0.92, 0.92, 0.92 ]
         nir: 0.9
         checker: [ 9, 7 ]
         checker_border: 0.05
         checker_dark: [ 0.04, 0.04, 0.04 ]
         checker_nir_dark: 0.06
      motion:
         keyframes:
            -
               frame: 0
               position: [ -0.1219, -0.0853, 1.1587 ]
               rotation_deg: [ 21.21, -1.72, 0.24 ]
            -
               frame: 1
               position: [ 0.1074, -0.0872, 1.1303 ]
               rotation_deg: [ 6.49, 14.65, -12.18 ]
            -
               frame: 2
               position: [ -0.1364, 0.1000, 1.1965 ]
               rotation_deg: [ 9.67, -22.91, 14.47 ]
            -
               frame: 3
               position: [ 0.1262, 0.0923, 1.1060 ]
               rotation_deg: [ -17.13, -24.25, 0.85 ]
            -
               frame: 4
               position: [ -0.0124, -0.0103, 1.1842 ]
               rotation_deg: [ -23.50, -1.80, -1.78 ]
            -
               frame: 5
               position: [ -0.1192, 0.0056, 1.1278 ]
               rotation_deg: [ -0.01, 8.12, -1.28 ]
            -
               frame: 6
               position: [ 0.1399, 0.0198, 1.1230 ]
               rotation_deg: [ 17.01, 10.39, -5.54 ]
            -
               frame: 7
               position: [ -0.0084, -0.1048, 1.1387 ]
               rotation_deg: [ 13.31, -4.98, 10.40 ]
            -
               frame: 8
               position: [ -0.2217, -0.1671, 1.4470 ]
               rotation_deg: [ -24.97, -14.51, 12.31 ]
            -
               frame: 9
               position: [ 0.2592, -0.1851, 1.4270 ]
               rotation_deg: [ -21.35, 6.47, 8.36 ]
            -
               frame: 10
               position: [ -0.2565, 0.1743, 1.4246 ]
               rotation_deg: [ 23.20, 12.90, -11.46 ]
            -
               frame: 11
               position: [ 0.2240, 0.1633, 1.4447 ]
               rotation_deg: [ 14.85, -16.12, 1.78 ]
            -
               frame: 12
               position: [ -0.0124, 0.0093, 1.4421 ]
               rotation_deg: [ -18.45, 7.19, -11.50 ]
            -
               frame: 13
               position: [ -0.2515, -0.0092, 1.4885 ]
               rotation_deg: [ 23.55, 15.17, -5.88 ]
            -
               frame: 14
               position: [ 0.2284, -0.0042, 1.4989 ]
               rotation_deg: [ 17.72, 7.09, -11.99 ]
            -
               frame: 15
               position: [ -0.0115, -0.1906, 1.4073 ]
               rotation_deg: [ 13.63, -8.55, -6.11 ]
            -
               frame: 16
               position: [ -0.3764, -0.2709, 1.7453 ]
               rotation_deg: [ -12.85, 5.06, -3.85 ]
            -
               frame: 17
               position: [ 0.3784, -0.2749, 1.7154 ]
               rotation_deg: [ 3.73, 18.33, -9.52 ]
            -
               frame: 18
               position: [ -0.3437, 0.2870, 1.7940 ]
               rotation_deg: [ -12.53, -15.51, 7.18 ]
            -
               frame: 19
               position: [ 0.3479, 0.2923, 1.7104 ]
               rotation_deg: [ 19.11, 5.18, -2.36 ]
            -
               frame: 20
               position: [ -0.0185, 0.0185, 1.7824 ]
               rotation_deg: [ -13.08, 10.23, -7.29 ]
            -
               frame: 21
               position: [ -0.3561, -0.0083, 1.7228 ]
               rotation_deg: [ -16.23, 11.02, -12.94 ]
            -
               frame: 22
               position: [ 0.3624, 0.0141, 1.7204 ]
               rotation_deg: [ 5.72, -10.99, 12.52 ]
            -
               frame: 23
               position: [ -0.0193, -0.2835, 1.7369 ]
               rotation_deg: [ -2.71, -21.98, -9.71 ]
