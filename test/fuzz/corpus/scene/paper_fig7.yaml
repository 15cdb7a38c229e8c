%YAML:1.0
---
# The paper's Fig. 7: a product box on a table behind a can. A band of the box just right of the can is
# seen by the ToF camera and the right CCD but hidden from the left CCD (and a narrower band left of the can
# is hidden from the right CCD). The box turns slowly on the table.
name: paper_fig7
rig: ../rigs/tricam.yaml
frames: 10
fps: 30
seed: 7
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
      name: wall
      type: plane
      size: [ 4., 3. ]
      position: [ 0., 0., 2.6 ]
      material:
         texture: ../textures/building.jpg
         uv_scale: [ 2., 1.5 ]
         nir: 0.7
   -
      name: table
      type: box
      size: [ 2., 0.04, 1.8 ]
      position: [ 0., 0.37, 1.5 ]
      material:
         color: [ 0.45, 0.3, 0.18 ]
         nir: 0.5
   -
      name: product
      type: box
      size: [ 0.2, 0.28, 0.12 ]
      position: [ 0.02, 0.21, 1.6 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
         patches:
            -
               face: 5
               uv_min: [ 0.3, 0.55 ]
               uv_max: [ 0.7, 0.85 ]
               color: [ 0.85, 0.08, 0.06 ]
      motion:
         turntable:
            axis: [ 0., -1., 0. ]
            center: [ 0.02, 0.21, 1.6 ]
            deg_per_frame: 2.
            start_deg: -10.
   -
      name: can
      type: cylinder
      radius: 0.035
      height: 0.3
      rotation_deg: [ -90., 0., 0. ]
      position: [ -0.06, 0.2, 0.95 ]
      material:
         texture: ../textures/orange.jpg
         nir: 0.55
   -
      name: ball
      type: sphere
      radius: 0.07
      position: [ 0.38, 0.28, 1.3 ]
      material:
         color: [ 0.2, 0.45, 0.85 ]
         nir: 0.6
