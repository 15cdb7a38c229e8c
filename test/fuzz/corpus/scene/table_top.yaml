%YAML:1.0
---
# A cluttered table top: 20 objects (boxes, cans, balls and a torus mesh textured with photographs) in front
# of a wall, the rig 1.45 m from the table's centre. Used for benchmarks and for the occlusion statistics of a
# realistic scene. The rig moves slightly sideways over the frames.
name: table_top
rig: ../rigs/tricam.yaml
frames: 10
fps: 30
seed: 11
rig_motion:
   keyframes:
      -
         frame: 0
         position: [ -0.05, 0., 0. ]
      -
         frame: 9
         position: [ 0.05, -0.02, 0. ]
         rotation_deg: [ 0., 2., 0. ]
light:
   direction: [ 0.3, -0.8, -0.5 ]
tof:
   integration_ms: 5.
objects:
   -
      name: wall
      type: plane
      size: [ 5.0, 4.0 ]
      position: [ 0.000, 0.000, 2.800 ]
      material:
         texture: ../textures/home.jpg
         uv_scale: [ 2.0, 1.5 ]
         nir: 0.7
   -
      name: floor
      type: plane
      size: [ 5.0, 3.0 ]
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.000, 0.900, 1.800 ]
      material:
         color: [ 0.5, 0.5, 0.52 ]
         nir: 0.5
   -
      name: table
      type: box
      size: [ 1.6, 0.04, 1.0 ]
      position: [ 0.000, 0.370, 1.450 ]
      material:
         color: [ 0.55, 0.38, 0.22 ]
         nir: 0.55
   -
      name: leg_fl
      type: cylinder
      radius: 0.025
      height: 0.5
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.700, 0.640, 1.050 ]
      material:
         color: [ 0.3, 0.3, 0.3 ]
         nir: 0.4
   -
      name: leg_fr
      type: cylinder
      radius: 0.025
      height: 0.5
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.700, 0.640, 1.050 ]
      material:
         color: [ 0.3, 0.3, 0.3 ]
         nir: 0.4
   -
      name: box0
      type: box
      size: [ 0.123, 0.091, 0.051 ]
      rotation_deg: [ 0.0, 26.997526567716804, 0.0 ]
      position: [ -0.500, 0.304, 1.200 ]
      material:
         texture: ../textures/fruits.jpg
         nir: 0.6
   -
      name: can1
      type: cylinder
      radius: 0.047
      height: 0.147
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.300, 0.277, 1.550 ]
      material:
         texture: ../textures/baboon.jpg
         nir: 0.54
   -
      name: ball2
      type: sphere
      radius: 0.046
      position: [ -0.100, 0.304, 1.250 ]
      material:
         color: [ 0.63, 0.26, 0.63 ]
         nir: 0.73
   -
      name: box3
      type: box
      size: [ 0.119, 0.131, 0.052 ]
      rotation_deg: [ 0.0, 29.242178958315648, 0.0 ]
      position: [ 0.120, 0.284, 1.700 ]
      material:
         texture: ../textures/butterfly.jpg
         nir: 0.68
   -
      name: can4
      type: cylinder
      radius: 0.048
      height: 0.135
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.300, 0.282, 1.300 ]
      material:
         texture: ../textures/orange.jpg
         nir: 0.66
   -
      name: ring5
      type: mesh
      mesh: ../meshes/torus.ply
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.500, 0.328, 1.600 ]
      material:
         color: [ 0.75, 0.48, 0.85 ]
         nir: 0.74
   -
      name: box6
      type: box
      size: [ 0.104, 0.187, 0.071 ]
      rotation_deg: [ 0.0, 0.5794387063247655, 0.0 ]
      position: [ -0.550, 0.257, 1.750 ]
      material:
         texture: ../textures/starry_night.jpg
         nir: 0.78
   -
      name: can7
      type: cylinder
      radius: 0.048
      height: 0.175
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.050, 0.262, 1.050 ]
      material:
         texture: ../textures/building.jpg
         nir: 0.59
   -
      name: ball8
      type: sphere
      radius: 0.035
      position: [ 0.420, 0.315, 1.050 ]
      material:
         color: [ 0.85, 0.79, 0.89 ]
         nir: 0.64
   -
      name: box9
      type: box
      size: [ 0.131, 0.116, 0.108 ]
      rotation_deg: [ 0.0, 5.88258818810278, 0.0 ]
      position: [ -0.250, 0.292, 1.000 ]
      material:
         texture: ../textures/baboon.jpg
         nir: 0.58
   -
      name: can10
      type: cylinder
      radius: 0.032
      height: 0.192
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ 0.200, 0.254, 1.450 ]
      material:
         texture: ../textures/apple.jpg
         nir: 0.79
   -
      name: box11
      type: box
      size: [ 0.147, 0.088, 0.093 ]
      rotation_deg: [ 0.0, -36.404780520317104, 0.0 ]
      position: [ -0.400, 0.306, 1.400 ]
      material:
         texture: ../textures/butterfly.jpg
         nir: 0.68
   -
      name: ball12
      type: sphere
      radius: 0.045
      position: [ 0.600, 0.305, 1.250 ]
      material:
         color: [ 0.69, 0.4, 0.81 ]
         nir: 0.79
   -
      name: can13
      type: cylinder
      radius: 0.031
      height: 0.108
      rotation_deg: [ -90.0, 0.0, 0.0 ]
      position: [ -0.050, 0.296, 1.850 ]
      material:
         texture: ../textures/happyfish.jpg
         nir: 0.6
   -
      name: box14
      type: box
      size: [ 0.147, 0.133, 0.117 ]
      rotation_deg: [ 0.0, 31.732771314208122, 0.0 ]
      position: [ 0.350, 0.283, 1.850 ]
      material:
         texture: ../textures/starry_night.jpg
         nir: 0.32
