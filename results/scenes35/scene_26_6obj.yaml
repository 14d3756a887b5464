format: rearrangement-scene/1
name: scene_26_6obj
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
  pose: [0.7139037977614089, 0.07021410143740131, -1.7595707050417084]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.03871042857784159, 0.14700604767348863]
  pose: [0.6086273326984986, 0.12606036096144557, 0.49740686287465286]
  mass: 0.256085075838104
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.0791844081093386, 0.11439714454024204, 0.1544187556941982]
  pose: [0.47511078482744135, -0.03205165853236497, 2.153444492766022]
  mass: 0.7437981670261691
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.05459968988924058, 0.1978629691428637]
  pose: [0.4678535819622507, 0.2857039993425373, 2.572579914990963]
  mass: 0.6804876701018726
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.05419795005918855, 0.09631469601382481, 0.12480926893533102]
  pose: [0.49496516554197284, -0.26244524503774, 1.2921526766837195]
  mass: 0.4495594039840811
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.0886514031421278, 0.11466272835074282, 0.10509193426351467]
  pose: [0.354179478632611, 0.16155778611521165, 2.783686720352228]
  mass: 0.2551755280823709
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
