%YAML:1.0
---
# Close range: objects 0.5-0.9 m from the rig on a table before a board at 1.3 m - a stack of two turned boxes
# with a can on top, a board leaning on the stack, a rod leaning sideways, a small box at 0.5 m, a ball at
# 0.55 m rolling left and a book leaning back. The CCDs' parallax is large (up to ~200 colour pixels), so the
# occluded bands are wide, and near the image edges the CCDs do not see everything the ToF camera sees.
# Integration 2 ms keeps the near returns below saturation.
name: close_range
rig: ../rigs/tricam.yaml
frames: 4
fps: 30
seed: 24
light:
   direction: [ 0.3, -0.8, -0.5 ]
   ambient: 0.35
   diffuse: 0.7
tof:
   supersample: 2
   integration_ms: 2.0
ccd:
   noise_sigma: 1.5
objects:
   -
      name: backboard
      type: plane
      size: [ 1.6, 1.2 ]
      position: [ 0.0, -0.1, 1.3 ]
      material:
         texture: ../textures/happyfish.jpg
         uv_scale: [ 1.0, 1.0 ]
         nir: 0.65
   -
      name: table
      type: box
      size: [ 1.2, 0.03, 1.0 ]
      position: [ 0.0, 0.215, 0.9 ]
      material:
         color: [ 0.6, 0.45, 0.3 ]
         nir: 0.55
   -
      name: stack_bottom
      type: box
      size: [ 0.22, 0.09, 0.16 ]
      rotation_deg: [ 0.0, 10.0, 0.0 ]
      position: [ -0.05, 0.155, 0.75 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
   -
      name: stack_middle
      type: box
      size: [ 0.16, 0.07, 0.12 ]
      rotation_deg: [ 0.0, -15.0, 0.0 ]
      position: [ -0.04, 0.075, 0.74 ]
      material:
         texture: ../textures/butterfly.jpg
         nir: 0.62
   -
      name: stack_can
      type: cylinder
      radius: 0.035
      height: 0.1
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.05, -0.01, 0.74 ]
      material:
         texture: ../textures/orange.jpg
         nir: 0.55
   -
      name: leaning_board
      type: box
      size: [ 0.2, 0.3, 0.012 ]
      rotation_deg: [ 0.0, 25.0, -20.0 ]
      position: [ 0.13, 0.06, 0.72 ]
      material:
         texture: ../textures/building.jpg
         nir: 0.65
   -
      name: ball
      type: sphere
      radius: 0.045
      position: [ 0.14, 0.155, 0.55 ]
      material:
         color: [ 0.9, 0.8, 0.15 ]
         nir: 0.7
      motion:
         keyframes:
            -
               frame: 0
               position: [ 0.14, 0.155, 0.55 ]
            -
               frame: 3
               position: [ 0.1, 0.155, 0.53 ]
               rotation_deg: [ 0, 0, 40 ]
   -
      name: leaning_rod
      type: cylinder
      radius: 0.025
      height: 0.35
      rotation_deg: [ -90.0, 0.0, 25.0 ]
      position: [ -0.2, 0.04, 0.62 ]
      material:
         color: [ 0.25, 0.25, 0.28 ]
         nir: 0.45
   -
      name: near_box
      type: box
      size: [ 0.08, 0.06, 0.08 ]
      rotation_deg: [ 0.0, 30.0, 0.0 ]
      position: [ -0.12, 0.17, 0.5 ]
      material:
         color: [ 0.8, 0.2, 0.5 ]
         nir: 0.6
   -
      name: book
      type: box
      size: [ 0.15, 0.22, 0.03 ]
      rotation_deg: [ -15.0, 20.0, 0.0 ]
      position: [ 0.25, 0.095, 1.05 ]
      material:
         texture: ../textures/starry_night.jpg
         nir: 0.7
