%YAML:1.0
---
# A rotating rig: the rig turns about its vertical axis from 15 degrees left to 15 degrees right over five
# frames (7.5 degrees per frame) in a room - a chair with thin legs, two poles, a stacked crate, a ball and a
# board at 60 degrees before a wall at 2.2 m. Objects enter and leave the view, and the occluded bands move
# across the ToF image from frame to frame.
name: rotating_rig
rig: ../rigs/tricam.yaml
frames: 5
fps: 30
seed: 25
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
         rotation_deg: [ 0.0, -15.0, 0.0 ]
      -
         frame: 4
         rotation_deg: [ 0.0, 15.0, 0.0 ]
objects:
   -
      name: wall
      type: plane
      size: [ 5.0, 3.0 ]
      position: [ 0.0, 0.0, 2.2 ]
      material:
         texture: ../textures/home.jpg
         uv_scale: [ 2.5, 1.5 ]
         nir: 0.7
   -
      name: floor
      type: plane
      size: [ 5.0, 3.0 ]
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.0, 0.8, 1.3 ]
      material:
         color: [ 0.5, 0.5, 0.52 ]
         nir: 0.5
   -
      name: chair_seat
      type: box
      size: [ 0.42, 0.03, 0.4 ]
      rotation_deg: [ 0.0, 20.0, 0.0 ]
      position: [ -0.45, 0.35, 1.2 ]
      material:
         color: [ 0.45, 0.28, 0.15 ]
         nir: 0.55
   -
      name: chair_leg0
      type: cylinder
      radius: 0.015
      height: 0.435
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.6773, 0.5825, 1.1018 ]
      material:
         color: [ 0.2, 0.2, 0.2 ]
         nir: 0.4
   -
      name: chair_leg1
      type: cylinder
      radius: 0.015
      height: 0.435
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.339, 0.5825, 0.9787 ]
      material:
         color: [ 0.2, 0.2, 0.2 ]
         nir: 0.4
   -
      name: chair_leg2
      type: cylinder
      radius: 0.015
      height: 0.435
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.561, 0.5825, 1.4213 ]
      material:
         color: [ 0.2, 0.2, 0.2 ]
         nir: 0.4
   -
      name: chair_leg3
      type: cylinder
      radius: 0.015
      height: 0.435
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.2227, 0.5825, 1.2982 ]
      material:
         color: [ 0.2, 0.2, 0.2 ]
         nir: 0.4
   -
      name: chair_back
      type: box
      size: [ 0.42, 0.4, 0.025 ]
      rotation_deg: [ -8.0, 20.0, 0.0 ]
      position: [ -0.385, 0.13, 1.3785 ]
      material:
         color: [ 0.45, 0.28, 0.15 ]
         nir: 0.55
   -
      name: pole_a
      type: cylinder
      radius: 0.025
      height: 1.8
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.1, -0.1, 0.8 ]
      material:
         color: [ 0.75, 0.75, 0.7 ]
         nir: 0.55
   -
      name: pole_b
      type: cylinder
      radius: 0.03
      height: 1.8
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.35, -0.1, 0.95 ]
      material:
         color: [ 0.3, 0.35, 0.6 ]
         nir: 0.45
   -
      name: crate
      type: box
      size: [ 0.4, 0.4, 0.4 ]
      rotation_deg: [ 0.0, -30.0, 0.0 ]
      position: [ 0.55, 0.6, 1.5 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
   -
      name: crate_top
      type: box
      size: [ 0.25, 0.2, 0.25 ]
      rotation_deg: [ 0.0, -10.0, 0.0 ]
      position: [ 0.5, 0.3, 1.5 ]
      material:
         texture: ../textures/butterfly.jpg
         nir: 0.62
   -
      name: ball
      type: sphere
      radius: 0.08
      position: [ 0.12, 0.1, 0.75 ]
      material:
         color: [ 0.2, 0.55, 0.9 ]
         nir: 0.65
   -
      name: board
      type: plane
      size: [ 0.5, 1.0 ]
      rotation_deg: [ 0.0, 60.0, 0.0 ]
      position: [ -0.8, 0.1, 1.6 ]
      material:
         texture: ../textures/starry_night.jpg
         nir: 0.7
