format: rearrangement-scene/1
name: scene_03_4obj
robot:
  model: wam7
  end_effector: hand
  base: [0.0, 0.0, 0.794, 0.0]
  start: [1.372009, 1.603093, -0.294131, 2.153389, -1.253575, 1.050114, 0.450333]
table:
  position: [0.5, 0.0]
  size: [0.6, 0.8]
  height: 0.74
push_height: 0.08
objects:
- name: target
  shape: box
  size: [0.08, 0.08, 0.18]
  pose: [0.3431935634068536, -0.02865116169590154, 0.08898191481745421]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.10048470197078047, 0.12623921433361157, 0.19669255579972927]
  pose: [0.5072227661364827, 0.17849387368809055, -0.8487548995658898]
  mass: 0.568337435137124
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.10189333602075246, 0.08306305215113821, 0.14278700520360943]
  pose: [0.6621322529087901, 0.08726229151083514, 2.5339840351449334]
  mass: 0.7463455712435336
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.05139155050730415, 0.14203871120455736]
  pose: [0.4896975614156925, -0.24129573908387877, -3.0926013898701945]
  mass: 0.7721734306956476
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
