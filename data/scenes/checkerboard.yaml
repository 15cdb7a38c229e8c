%YAML:1.0
---
# Calibration captures: a 9 x 7-square checkerboard (8 x 6 inner corners, 60 mm squares, white border) at 18
# poses, one per frame, in front of a distant grey wall. Dark squares reflect little at 850 nm, so the board
# shows in the ToF amplitude image as in the colour images. The board frame: origin at the board centre,
# x along the columns, y along the rows, z = 0 on the board.
name: checkerboard
rig: ../rigs/tricam.yaml
frames: 18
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
               position: [ 0.0435, 0.0354, 1.5237 ]
               rotation_deg: [ 24.78, 13.43, 10.14 ]
            -
               frame: 1
               position: [ -0.0062, 0.0532, 1.1674 ]
               rotation_deg: [ 8.34, 22.45, -9.28 ]
            -
               frame: 2
               position: [ -0.0456, 0.0053, 1.4314 ]
               rotation_deg: [ 4.14, -27.27, -6.80 ]
            -
               frame: 3
               position: [ 0.0749, 0.0319, 1.3177 ]
               rotation_deg: [ -19.06, 16.64, -8.67 ]
            -
               frame: 4
               position: [ -0.0672, -0.0598, 1.5205 ]
               rotation_deg: [ 20.80, -16.27, -6.83 ]
            -
               frame: 5
               position: [ 0.0670, -0.0253, 1.7395 ]
               rotation_deg: [ 25.84, 2.20, 4.27 ]
            -
               frame: 6
               position: [ 0.0794, 0.0229, 1.2729 ]
               rotation_deg: [ 26.13, 22.05, -4.83 ]
            -
               frame: 7
               position: [ -0.0601, -0.0425, 1.3667 ]
               rotation_deg: [ -24.35, -11.12, 2.47 ]
            -
               frame: 8
               position: [ 0.0320, -0.0195, 1.1520 ]
               rotation_deg: [ -10.64, 17.84, -0.46 ]
            -
               frame: 9
               position: [ -0.0034, 0.0246, 1.3395 ]
               rotation_deg: [ -24.81, 26.61, -11.45 ]
            -
               frame: 10
               position: [ 0.0621, -0.0578, 1.5999 ]
               rotation_deg: [ 16.11, -7.49, 1.88 ]
            -
               frame: 11
               position: [ -0.0816, -0.0383, 1.1554 ]
               rotation_deg: [ 25.49, -16.99, 6.14 ]
            -
               frame: 12
               position: [ 0.0796, -0.0187, 1.7078 ]
               rotation_deg: [ -8.13, 1.38, 6.61 ]
            -
               frame: 13
               position: [ 0.0447, 0.0357, 1.2148 ]
               rotation_deg: [ 20.14, -25.95, 10.70 ]
            -
               frame: 14
               position: [ -0.0287, 0.0133, 1.2047 ]
               rotation_deg: [ 23.41, -8.96, 10.18 ]
            -
               frame: 15
               position: [ -0.0338, -0.0220, 1.4771 ]
               rotation_deg: [ -18.06, -23.62, -8.43 ]
            -
               frame: 16
               position: [ 0.0894, -0.0406, 1.5635 ]
               rotation_deg: [ -25.28, 27.26, 0.80 ]
            -
               frame: 17
               position: [ -0.0473, 0.0113, 1.3935 ]
               rotation_deg: [ 18.27, -2.48, -1.88 ]
