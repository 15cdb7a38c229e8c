%YAML:1.0
---
# Thin occluders near the rig: three poles (2, 3 and 4 cm radius) 0.65-0.9 m from the rig in front of a
# textured wall at 2 m, a board just behind and right of the middle pole slanted 65 degrees to the ToF
# camera's line of sight (70 to the left CCD's), a second board at 66 degrees on the left, and a ball at 0.6 m
# drifting right. Each pole casts a band on the wall that the ToF camera sees but one CCD does not (right of
# the pole for the left CCD, left of it for the right CCD); the bands are wider than the poles, so they are
# separate regions.
name: thin_poles
rig: ../rigs/tricam.yaml
frames: 4
fps: 30
seed: 21
light:
   direction: [ 0.3, -0.8, -0.5 ]
   ambient: 0.35
   diffuse: 0.7
tof:
   supersample: 2
   integration_ms: 2.5
ccd:
   noise_sigma: 1.5
objects:
   -
      name: wall
      type: plane
      size: [ 4.0, 3.0 ]
      position: [ 0.0, 0.0, 2.0 ]
      material:
         texture: ../textures/building.jpg
         uv_scale: [ 2.0, 1.5 ]
         nir: 0.7
   -
      name: floor
      type: plane
      size: [ 4.0, 3.0 ]
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.0, 0.75, 1.2 ]
      material:
         color: [ 0.5, 0.5, 0.52 ]
         nir: 0.5
   -
      name: pole_left
      type: cylinder
      radius: 0.03
      height: 1.6
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.22, -0.05, 0.75 ]
      material:
         color: [ 0.35, 0.35, 0.37 ]
         nir: 0.45
   -
      name: pole_mid
      type: cylinder
      radius: 0.02
      height: 1.6
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.04, -0.05, 0.9 ]
      material:
         color: [ 0.7, 0.68, 0.62 ]
         nir: 0.55
   -
      name: pole_right
      type: cylinder
      radius: 0.04
      height: 1.6
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.21, -0.05, 0.65 ]
      material:
         color: [ 0.15, 0.2, 0.45 ]
         nir: 0.4
   -
      name: board_steep
      type: plane
      size: [ 0.3, 1.2 ]
      rotation_deg: [ 0.0, -57.0, 0.0 ]
      position: [ 0.14, 0.15, 1.0 ]
      material:
         texture: ../textures/starry_night.jpg
         nir: 0.65
   -
      name: board_left
      type: plane
      size: [ 0.35, 1.1 ]
      rotation_deg: [ 0.0, 50.0, 0.0 ]
      position: [ -0.36, 0.2, 1.25 ]
      material:
         texture: ../textures/baboon.jpg
         nir: 0.6
   -
      name: ball
      type: sphere
      radius: 0.07
      position: [ -0.08, 0.15, 0.6 ]
      material:
         color: [ 0.85, 0.25, 0.1 ]
         nir: 0.65
      motion:
         keyframes:
            -
               frame: 0
               position: [ -0.08, 0.15, 0.6 ]
            -
               frame: 3
               position: [ -0.02, 0.13, 0.62 ]
