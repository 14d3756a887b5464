format: rearrangement-scene/1
name: scene_18_5obj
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
  pose: [0.6767855494589923, -0.2266912251003328, 2.2696057716475817]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.10050899944052699, 0.058886757809163144, 0.13112253159159426]
  pose: [0.5059256167114397, 0.049608917096985394, 0.1985843696356442]
  mass: 0.6939111882830007
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.030871196701209563, 0.1377418823190631]
  pose: [0.40972690713099746, -0.14304580847898063, 0.5847518075281708]
  mass: 0.7005184024938678
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.059098761657141466, 0.1124619834336558, 0.1898899915417253]
  pose: [0.6449252279741244, -0.06796807960976697, -1.6824479368546876]
  mass: 0.3465995339832765
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.10802794598918125, 0.11240975592712518, 0.14592662030206827]
  pose: [0.6767546885778724, 0.1550785718237888, 2.045733693996098]
  mass: 0.20794663922657558
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
