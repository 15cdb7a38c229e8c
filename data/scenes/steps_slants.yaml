%YAML:1.0
---
# Slanted planes and steps: a five-step staircase of boxes (11 cm rise, 15 cm run, each step 12 cm narrower)
# turned 35 degrees about the vertical, on a floor before a wall at 2.6 m, and planes slanted 50 and 70
# degrees about the vertical, a ramp tilted 40 degrees about x and a thin board turned about all three axes.
# The rig looks 14 degrees down. The stairs' riser edges and side faces and the steep planes give occluded
# bands whose width changes along the edge.
name: steps_slants
rig: ../rigs/tricam.yaml
frames: 3
fps: 30
seed: 23
light:
   direction: [ 0.3, -0.8, -0.5 ]
   ambient: 0.35
   diffuse: 0.7
tof:
   supersample: 2
   integration_ms: 5.0
ccd:
   noise_sigma: 1.5
rig_motion:
   keyframes:
      -
         frame: 0
         rotation_deg: [ -14.0, 0.0, 0.0 ]
objects:
   -
      name: wall
      type: plane
      size: [ 5.0, 4.0 ]
      position: [ 0.0, 0.0, 2.6 ]
      material:
         texture: ../textures/starry_night.jpg
         uv_scale: [ 1.5, 1.0 ]
         nir: 0.7
   -
      name: floor
      type: plane
      size: [ 5.0, 3.5 ]
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.0, 0.8, 1.6 ]
      material:
         color: [ 0.55, 0.52, 0.48 ]
         nir: 0.5
   -
      name: step0
      type: box
      size: [ 0.5, 0.11, 0.15 ]
      rotation_deg: [ 0.0, 35.0, 0.0 ]
      position: [ -0.407, 0.745, 1.2614 ]
      material:
         color: [ 0.75, 0.55, 0.3 ]
         nir: 0.55
   -
      name: step1
      type: box
      size: [ 0.44, 0.22, 0.15 ]
      rotation_deg: [ 0.0, 35.0, 0.0 ]
      position: [ -0.3209, 0.69, 1.3843 ]
      material:
         color: [ 0.67, 0.55, 0.4 ]
         nir: 0.58
   -
      name: step2
      type: box
      size: [ 0.38, 0.33, 0.15 ]
      rotation_deg: [ 0.0, 35.0, 0.0 ]
      position: [ -0.2349, 0.635, 1.5072 ]
      material:
         color: [ 0.59, 0.55, 0.5 ]
         nir: 0.61
   -
      name: step3
      type: box
      size: [ 0.32, 0.44, 0.15 ]
      rotation_deg: [ 0.0, 35.0, 0.0 ]
      position: [ -0.1489, 0.58, 1.6301 ]
      material:
         color: [ 0.51, 0.55, 0.6 ]
         nir: 0.64
   -
      name: step4
      type: box
      size: [ 0.26, 0.55, 0.15 ]
      rotation_deg: [ 0.0, 35.0, 0.0 ]
      position: [ -0.0628, 0.525, 1.7529 ]
      material:
         color: [ 0.43, 0.55, 0.7 ]
         nir: 0.67
   -
      name: slant_y50
      type: plane
      size: [ 0.4, 0.6 ]
      rotation_deg: [ 0.0, -50.0, 0.0 ]
      position: [ 0.36, 0.35, 1.35 ]
      material:
         texture: ../textures/building.jpg
         nir: 0.65
   -
      name: slant_y70
      type: plane
      size: [ 0.45, 0.5 ]
      rotation_deg: [ 0.0, 70.0, 0.0 ]
      position: [ 0.12, 0.42, 1.95 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
   -
      name: ramp_x40
      type: plane
      size: [ 0.3, 0.45 ]
      rotation_deg: [ -40.0, 0.0, 0.0 ]
      position: [ 0.2, 0.66, 0.95 ]
      material:
         color: [ 0.3, 0.45, 0.8 ]
         nir: 0.6
   -
      name: slant_xyz
      type: box
      size: [ 0.22, 0.3, 0.02 ]
      rotation_deg: [ 25.0, -55.0, 10.0 ]
      position: [ -0.05, 0.5, 1.2 ]
      material:
         texture: ../textures/baboon.jpg
         nir: 0.6
