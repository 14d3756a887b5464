format: rearrangement-scene/1
name: scene_24_4obj
robot:
  model: panda
  end_effector: push_frame
  base: [0.0, 0.0, 0.74, 0.0]
  start: [0.248403, 0.015913, 0.395164, -2.364603, -0.008869, 2.379274, 1.565239]
table:
  position: [0.475, 0.0]
  size: [0.45, 0.8]
  height: 0.74
push_height: 0.12
objects:
- name: target
  shape: box
  size: [0.08, 0.08, 0.18]
  pose: [0.33624481382822446, 0.0164910701777915, -3.139773739147665]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.09521976519525296, 0.12454942712120674, 0.1671267171258478]
  pose: [0.46544494664141534, -0.07804448053450519, -1.586219630207187]
  mass: 0.48336657293213925
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.05322955096789518, 0.15371352002842065]
  pose: [0.49613917300943366, -0.27719041595087374, 0.6983404139524367]
  mass: 0.7285125719213279
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.034548562771786015, 0.1246833011553479]
  pose: [0.5026848966530156, 0.2715968379263426, -2.9513561765655263]
  mass: 0.37891411565921573
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
