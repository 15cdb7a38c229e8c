%YAML:1.0
---
# Surfaces facing away from one camera: on a table, two long boxes whose inner side faces lie in vertical
# planes passing between the ToF camera and one CCD (so the ToF camera sees them at a grazing angle, one CCD
# from behind), two flat panels turned nearly edge-on the same way, two pipes lying along the view (grazing
# everywhere) and two standing cans (the ToF camera sees a sliver of each side that a CCD does not). The rig
# looks 16 degrees down.
name: facing_away
rig: ../rigs/tricam.yaml
frames: 4
fps: 30
seed: 22
light:
   direction: [ 0.3, -0.8, -0.5 ]
   ambient: 0.35
   diffuse: 0.7
tof:
   supersample: 2
   integration_ms: 3.0
ccd:
   noise_sigma: 1.5
rig_motion:
   keyframes:
      -
         frame: 0
         rotation_deg: [ -16.0, 0.0, 0.0 ]
objects:
   -
      name: wall
      type: plane
      size: [ 4.0, 3.0 ]
      position: [ 0.0, 0.0, 2.2 ]
      material:
         texture: ../textures/home.jpg
         uv_scale: [ 2.0, 1.5 ]
         nir: 0.7
   -
      name: table
      type: box
      size: [ 1.6, 0.04, 1.3 ]
      position: [ 0.0, 0.34, 1.2 ]
      material:
         color: [ 0.55, 0.38, 0.22 ]
         nir: 0.55
   -
      name: long_box_r
      type: box
      size: [ 0.08, 0.16, 0.5 ]
      rotation_deg: [ 0.0, 3.0, 0.0 ]
      position: [ 0.1345, 0.24, 0.8479 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
   -
      name: long_box_l
      type: box
      size: [ 0.07, 0.22, 0.45 ]
      rotation_deg: [ 0.0, -4.0, 0.0 ]
      position: [ -0.1378, 0.21, 0.8976 ]
      material:
         texture: ../textures/butterfly.jpg
         nir: 0.62
   -
      name: panel_r
      type: box
      size: [ 0.04, 0.26, 0.3 ]
      rotation_deg: [ 0.0, 12.0, 0.0 ]
      position: [ 0.3978, 0.19, 1.4458 ]
      material:
         texture: ../textures/starry_night.jpg
         nir: 0.7
   -
      name: panel_l
      type: box
      size: [ 0.05, 0.2, 0.28 ]
      rotation_deg: [ 0.0, -14.0, 0.0 ]
      position: [ -0.4209, 0.22, 1.344 ]
      material:
         color: [ 0.2, 0.6, 0.3 ]
         nir: 0.6
   -
      name: pipe_r
      type: cylinder
      radius: 0.045
      height: 0.55
      position: [ 0.3, 0.275, 1.25 ]
      material:
         texture: ../textures/orange.jpg
         nir: 0.55
   -
      name: pipe_l
      type: cylinder
      radius: 0.035
      height: 0.6
      rotation_deg: [ 0.0, -20.0, 0.0 ]
      position: [ -0.32, 0.285, 1.3 ]
      material:
         color: [ 0.7, 0.7, 0.75 ]
         nir: 0.5
   -
      name: can_r
      type: cylinder
      radius: 0.05
      height: 0.14
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.27, 0.25, 0.72 ]
      material:
         texture: ../textures/apple.jpg
         nir: 0.6
   -
      name: can_l
      type: cylinder
      radius: 0.045
      height: 0.17
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.25, 0.235, 0.78 ]
      material:
         texture: ../textures/happyfish.jpg
         nir: 0.58
