%YAML:1.0
---
# A vertical tricam rig (virtual): the SR4000 of tricam.yaml between two 1024x768 CCDs about 0.09 m above
# ("top") and below ("bottom") it, so the occlusion scans run along columns. Poses map ToF-frame points into
# each camera: x_c = R x + t; a camera centred at c (ToF frame, y down) has t = -R c, so the top camera
# (c ~ (0, -0.09, 0)) has t_y ~ +0.09.
tof:
   name: tof
   width: 176
   height: 144
   fx: 250.6
   fy: 250.6
   cx: 88.
   cy: 72.
   distortion: [ -0.85, 0.54, 0., 0., 0. ]
cameras:
   -
      name: top
      width: 1024
      height: 768
      fx: 1050.4
      fy: 1048.8
      cx: 515.6
      cy: 388.1
      distortion: [ -0.117, 0.079, 0.0005, -0.0003, -0.011 ]
      rvec: [ -0.012, 0.003, 0.002 ]
      t: [ 0.002170031, 0.089985124, -0.003203441 ]
   -
      name: bottom
      width: 1024
      height: 768
      fx: 1048.1
      fy: 1046.2
      cx: 508.3
      cy: 383.9
      distortion: [ -0.120, 0.084, -0.0004, 0.0004, -0.014 ]
      rvec: [ 0.014, -0.002, -0.001 ]
      t: [ -0.002934512, -0.089979376, -0.002811027 ]
