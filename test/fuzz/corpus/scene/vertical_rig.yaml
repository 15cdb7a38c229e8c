%YAML:1.0
---
# The vertical rig (rigs/tricam_vertical.yaml: CCDs 9 cm above and below the ToF camera, column scans): three
# horizontal rails 0.7-0.85 m from the rig before a wall at 2 m, a two-board shelf at 1.35 m with a box, a can
# and a flat book, and a ball at 0.6 m in front of the lower rails, rising slowly. Each rail hides a
# horizontal band of the wall below it from the top CCD and above it from the bottom one; the shelf boards
# hide bands of the wall and the objects.
name: vertical_rig
rig: ../rigs/tricam_vertical.yaml
frames: 4
fps: 30
seed: 26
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
      name: wall
      type: plane
      size: [ 4.0, 3.0 ]
      position: [ 0.0, 0.0, 2.0 ]
      material:
         texture: ../textures/building.jpg
         uv_scale: [ 2.0, 1.5 ]
         nir: 0.7
   -
      name: rail0
      type: cylinder
      radius: 0.02
      height: 2.0
      rotation_deg: [ 0.0, 90.0, 0.0 ]
      position: [ 0.0, -0.16, 0.7 ]
      material:
         color: [ 0.6, 0.6, 0.65 ]
         nir: 0.5
   -
      name: rail1
      type: cylinder
      radius: 0.03
      height: 2.0
      rotation_deg: [ 0.0, 90.0, 0.0 ]
      position: [ 0.0, 0.02, 0.85 ]
      material:
         color: [ 0.45, 0.6, 0.65 ]
         nir: 0.5
   -
      name: rail2
      type: cylinder
      radius: 0.025
      height: 2.0
      rotation_deg: [ 0.0, 90.0, 0.0 ]
      position: [ 0.0, 0.17, 0.75 ]
      material:
         color: [ 0.3, 0.6, 0.65 ]
         nir: 0.5
   -
      name: shelf
      type: box
      size: [ 0.9, 0.03, 0.3 ]
      position: [ 0.15, -0.05, 1.35 ]
      material:
         color: [ 0.7, 0.6, 0.45 ]
         nir: 0.6
   -
      name: shelf_low
      type: box
      size: [ 0.9, 0.03, 0.3 ]
      position: [ 0.15, 0.3, 1.35 ]
      material:
         color: [ 0.7, 0.6, 0.45 ]
         nir: 0.6
   -
      name: shelf_side_l
      type: box
      size: [ 0.03, 0.8, 0.3 ]
      position: [ -0.315, 0.05, 1.35 ]
      material:
         color: [ 0.6, 0.5, 0.38 ]
         nir: 0.55
   -
      name: shelf_side_r
      type: box
      size: [ 0.03, 0.8, 0.3 ]
      position: [ 0.615, 0.05, 1.35 ]
      material:
         color: [ 0.6, 0.5, 0.38 ]
         nir: 0.55
   -
      name: shelf_box
      type: box
      size: [ 0.18, 0.17, 0.12 ]
      rotation_deg: [ 0.0, 15.0, 0.0 ]
      position: [ 0.05, -0.15, 1.35 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
   -
      name: shelf_can
      type: cylinder
      radius: 0.04
      height: 0.14
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.3, -0.135, 1.32 ]
      material:
         texture: ../textures/orange.jpg
         nir: 0.55
   -
      name: book_flat
      type: box
      size: [ 0.22, 0.05, 0.16 ]
      rotation_deg: [ 0.0, -10.0, 0.0 ]
      position: [ -0.15, 0.26, 1.33 ]
      material:
         texture: ../textures/starry_night.jpg
         nir: 0.7
   -
      name: ball
      type: sphere
      radius: 0.07
      position: [ 0.1, 0.06, 0.6 ]
      material:
         color: [ 0.9, 0.3, 0.2 ]
         nir: 0.65
      motion:
         keyframes:
            -
               frame: 0
               position: [ 0.1, 0.06, 0.6 ]
            -
               frame: 3
               position: [ 0.1, 0.02, 0.6 ]
