format: rearrangement-scene/1
name: scene_31_4obj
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
  pose: [0.6860517470970313, -0.23197545586600052, 2.5331926254219095]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.04987178340906229, 0.18079074513295945]
  pose: [0.5496564321265137, -0.31993950284203126, -2.728073924097111]
  mass: 0.7928954444796963
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.04784428232235437, 0.1107137110794646]
  pose: [0.4415616110138392, -0.1483749167735975, 1.0227939681387541]
  mass: 0.3659611673934601
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.06936184183722593, 0.07510393619562378, 0.10313111553249679]
  pose: [0.4049150052388198, 0.16342022964975844, 2.9549577602082637]
  mass: 0.26467769630750654
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
