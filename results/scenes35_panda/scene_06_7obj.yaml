format: rearrangement-scene/1
name: scene_06_7obj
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
  pose: [0.5283510533976135, -0.2877396118659489, 2.8296886054968065]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.03735847999196057, 0.1280116793977168]
  pose: [0.47212654628150663, 0.08250572993273686, -2.5392000168893585]
  mass: 0.44017241721259487
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.051072843102448216, 0.15794502478182587]
  pose: [0.49454951624471466, -0.14174800914261348, -2.7830259114185614]
  mass: 0.4087436973457903
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.053232821295455895, 0.1623375099991678]
  pose: [0.5719746790835317, 0.2770086127190329, -1.2893695514240564]
  mass: 0.3677083082547514
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.05051297065612846, 0.10123124513448008]
  pose: [0.5879857043913842, 0.16771668173160814, 1.2815420129467663]
  mass: 0.6134320953772081
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.10631588276082134, 0.07211148035474971, 0.19741497255102441]
  pose: [0.3804210967199486, -0.033062457706585224, 1.1929075124868582]
  mass: 0.7201524476557797
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: can6
  shape: cylinder
  size: [0.0361476257375611, 0.10429355444372847]
  pose: [0.35813878630607987, 0.1286203759491057, 0.8972833945138774]
  mass: 0.693977962548989
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
