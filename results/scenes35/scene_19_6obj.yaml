format: rearrangement-scene/1
name: scene_19_6obj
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
  pose: [0.53028348099565, 0.20568266657086987, 0.9782965539683435]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.032722057335372735, 0.1883222207412111]
  pose: [0.3987445149566101, 0.19196799806692189, -2.451674991364489]
  mass: 0.49094791772783936
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.07363693283372627, 0.11384541195237151, 0.17420755806303234]
  pose: [0.4172810360972104, 0.02936998842599403, -0.11956095234773745]
  mass: 0.27494330522490185
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.03660971978676453, 0.13969394432486126]
  pose: [0.6892011604068468, 0.3233985954877642, -1.1214730726368947]
  mass: 0.20341004956934347
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.1185757171114063, 0.13960673811582192, 0.1059659412856751]
  pose: [0.6523137902970371, -0.06890907284217268, -2.5709511374186773]
  mass: 0.6435970016152006
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: can5
  shape: cylinder
  size: [0.054207315694915756, 0.18898353840118817]
  pose: [0.4108847276899773, -0.19916913870028036, -2.8748435281195537]
  mass: 0.46293672591528745
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
