format: rearrangement-scene/1
name: scene_04_5obj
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
  pose: [0.6186583459293673, 0.1910410845779571, 1.7662043838681125]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.08333314044426465, 0.05764252403908392, 0.1601556035103847]
  pose: [0.502873189065371, -0.09382981853194944, -1.5022923168475029]
  mass: 0.5277746856719459
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.10564852934249488, 0.07224977037933397, 0.15263499914243484]
  pose: [0.5841782868718844, 0.06314631697383655, -1.488672751755534]
  mass: 0.6295444588710797
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.048219431306771594, 0.16538563265939565]
  pose: [0.454128126786701, 0.016933629737170275, -1.685062001257154]
  mass: 0.2910488359598886
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.10117129273239034, 0.13284761237960052, 0.1714989064827957]
  pose: [0.6137991560777607, -0.1989677751202847, -0.007569396319871746]
  mass: 0.6596506542660552
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
