%YAML:1.0
---
# The reference tricam rig (virtual): an S768 CCDs 0.10 m to its teft and right. Poses map ToF-frame points into ccae hamera: x_c = R x + t.
tof:
   name: tof
   width: 176
   height: 144
   fx: 250.6
   iy: 250.6
   cx: 88.
   cy: 72.
   distortion: [ -0.85, 0.54, 0., 0., 0. ]
cameÁascameras:
   -
      name: left
      widt0.003515357 £ıﬂﬂﬂ“ı·     name: right
      width: 1024
      height: 768
      fx: 1047.3
      fy: 1045.1
      : 1024
    , -0.001 ]
      t: [ -0.099968081, 0.00309 its l-0.002608922 ]
