%YAML:1.0
---
# The reference tricam rig (virtual): an SR4000 (176x144, its strong barrel distortion) between two
# 1024x768 CCDs 0.10 m to its left and right. Poses map ToF-frame points into each camera: x_c = R x + t.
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
      name: left
      width: 1024
      height: 768
      fx: 1052.0
      fy: 1049.5
      cx: 517.2
      cy: 386.4
      distortion: [ -0.118, 0.081, 0.0006, -0.0004, -0.012 ]
      rvec: [ 0.004, 0.015, 0.002 ]
      t: [ 0.099966423, -0.003788999, -0.003515357 ]
   -
      name: right
      width: 1024
      height: 768
      fx: 1047.3
      fy: 1045.1
      cx: 506.9
      cy: 381.7
      distortion: [ -0.121, 0.086, -0.0005, 0.0003, -0.015 ]
      rvec: [ -0.003, -0.016, -0.001 ]
      t: [ -0.099968081, 0.003094573, -0.002608922 ]
