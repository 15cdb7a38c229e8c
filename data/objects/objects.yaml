%YAML:1.0
---
# tricam's recognition object set: 10 objects in 5 look-alike pairs (name_a / name_b). Both members of a pair
# have the same shape and base photo texture and differ only in the colour of one label patch (on the box
# face or the part of the wrap that faces the cameras at yaw 0). Parts of a composite object are named
# OBJECT.PART and move with it. Objects stand on the table at x = 0, z = 1.0 m; tricam-recognition moves
# them per frame (yaw about their vertical axis, shifts on the table). `occluder` is the bar placed in
# front of the object in the test frames; its colour is set per frame by the experiment (README.md).
name: recognition_objects
rig: ../rigs/tricam.yaml
frames: 1
fps: 30
seed: 11
light:
   direction: [ 0.3, -0.8, -0.5 ]
   ambient: 0.35
   diffuse: 0.7
tof:
   supersample: 2
   integration_ms: 5.
ccd:
   noise_sigma: 1.5
objects:
   -
      name: table
      type: box
      size: [ 1.6, 0.04, 1.4 ]
      position: [ 0., 0.22, 1.2 ]
      material:
         color: [ 0.45, 0.3, 0.18 ]
         nir: 0.5
   -
      name: occluder
      type: box
      size: [ 0.025, 0.32, 0.02 ]
      position: [ 0., 0.04, 0.55 ]
      material:
         color: [ 0.5, 0.5, 0.5 ]
         nir: 0.6
   # Household occluders (--occluder household): simple primitives textured with the photo textures, placed
   # per frame by the experiment (position and height here are ignored; the rotation is kept).
   -
      name: household.mug
      type: cylinder
      radius: 0.04
      height: 0.10
      position: [ 0., 0., 0.5 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/happyfish.jpg
         nir: 0.6
   -
      name: household.bottle
      type: cylinder
      radius: 0.035
      height: 0.25
      position: [ 0., 0., 0.5 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/starry_night.jpg
         nir: 0.55
   -
      name: household.box
      type: box
      size: [ 0.10, 0.16, 0.06 ]
      position: [ 0., 0., 0.5 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
   -
      name: household.blob
      type: sphere
      radius: 0.045
      position: [ 0., 0., 0.5 ]
      material:
         texture: ../textures/baboon.jpg
         nir: 0.65
   -
      name: household.chair_leg
      type: cylinder
      radius: 0.018
      height: 0.60
      position: [ 0., 0., 0.5 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/building.jpg
         nir: 0.5
   -
      name: cereal_a
      type: box
      size: [ 0.14, 0.2, 0.06 ]
      position: [ 0, 0.1, 1 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
         patches:
            -
               face: 5
               uv_min: [ 0.36, 0.45 ]
               uv_max: [ 0.64, 0.75 ]
               color: [ 0.85, 0.06, 0.05 ]
   -
      name: cereal_b
      type: box
      size: [ 0.14, 0.2, 0.06 ]
      position: [ 0, 0.1, 1 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
         patches:
            -
               face: 5
               uv_min: [ 0.36, 0.45 ]
               uv_max: [ 0.64, 0.75 ]
               color: [ 0.05, 0.15, 0.85 ]
   -
      name: can_a
      type: cylinder
      radius: 0.035
      height: 0.12
      position: [ 0, 0.14, 1 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/orange.jpg
         nir: 0.55
         patches:
            -
               face: 0
               uv_min: [ 0.68, 0.25 ]
               uv_max: [ 0.82, 0.75 ]
               color: [ 0.05, 0.6, 0.1 ]
   -
      name: can_b
      type: cylinder
      radius: 0.035
      height: 0.12
      position: [ 0, 0.14, 1 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/orange.jpg
         nir: 0.55
         patches:
            -
               face: 0
               uv_min: [ 0.68, 0.25 ]
               uv_max: [ 0.82, 0.75 ]
               color: [ 0.4, 0.05, 0.7 ]
   -
      name: bottle_a
      type: cylinder
      radius: 0.04
      height: 0.16
      position: [ 0, 0.12, 1 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/happyfish.jpg
         nir: 0.5
         patches:
            -
               face: 0
               uv_min: [ 0.68, 0.3 ]
               uv_max: [ 0.82, 0.7 ]
               color: [ 0.9, 0.8, 0.05 ]
   -
      name: bottle_a.shoulder
      type: sphere
      radius: 0.04
      position: [ 0, 0.04, 1 ]
      material:
         texture: ../textures/happyfish.jpg
         nir: 0.5
   -
      name: bottle_a.neck
      type: cylinder
      radius: 0.015
      height: 0.07
      position: [ 0, -0.025, 1 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/happyfish.jpg
         nir: 0.5
   -
      name: bottle_b
      type: cylinder
      radius: 0.04
      height: 0.16
      position: [ 0, 0.12, 1 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/happyfish.jpg
         nir: 0.5
         patches:
            -
               face: 0
               uv_min: [ 0.68, 0.3 ]
               uv_max: [ 0.82, 0.7 ]
               color: [ 0.05, 0.7, 0.8 ]
   -
      name: bottle_b.shoulder
      type: sphere
      radius: 0.04
      position: [ 0, 0.04, 1 ]
      material:
         texture: ../textures/happyfish.jpg
         nir: 0.5
   -
      name: bottle_b.neck
      type: cylinder
      radius: 0.015
      height: 0.07
      position: [ 0, -0.025, 1 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/happyfish.jpg
         nir: 0.5
   -
      name: cup_a
      type: cylinder
      radius: 0.045
      height: 0.1
      position: [ 0, 0.15, 1 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/home.jpg
         nir: 0.6
         patches:
            -
               face: 0
               uv_min: [ 0.68, 0.3 ]
               uv_max: [ 0.82, 0.7 ]
               color: [ 0.8, 0.05, 0.5 ]
   -
      name: cup_a.handle
      type: box
      size: [ 0.016, 0.06, 0.012 ]
      position: [ 0.053, 0.15, 1 ]
      material:
         texture: ../textures/home.jpg
         nir: 0.6
   -
      name: cup_b
      type: cylinder
      radius: 0.045
      height: 0.1
      position: [ 0, 0.15, 1 ]
      rotation_deg: [ -90, 0, 0 ]
      material:
         texture: ../textures/home.jpg
         nir: 0.6
         patches:
            -
               face: 0
               uv_min: [ 0.68, 0.3 ]
               uv_max: [ 0.82, 0.7 ]
               color: [ 0.3, 0.75, 0.05 ]
   -
      name: cup_b.handle
      type: box
      size: [ 0.016, 0.06, 0.012 ]
      position: [ 0.053, 0.15, 1 ]
      material:
         texture: ../textures/home.jpg
         nir: 0.6
   -
      name: carton_a
      type: box
      size: [ 0.07, 0.22, 0.07 ]
      position: [ 0, 0.09, 1 ]
      material:
         texture: ../textures/apple.jpg
         nir: 0.6
         patches:
            -
               face: 5
               uv_min: [ 0.2, 0.3 ]
               uv_max: [ 0.8, 0.55 ]
               color: [ 0.95, 0.4, 0.02 ]
   -
      name: carton_b
      type: box
      size: [ 0.07, 0.22, 0.07 ]
      position: [ 0, 0.09, 1 ]
      material:
         texture: ../textures/apple.jpg
         nir: 0.6
         patches:
            -
               face: 5
               uv_min: [ 0.2, 0.3 ]
               uv_max: [ 0.8, 0.55 ]
               color: [ 0.1, 0.1, 0.6 ]
