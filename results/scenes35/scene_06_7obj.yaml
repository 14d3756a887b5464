format: rearrangement-scene/1
name: scene_06_7obj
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
  pose: [0.5711347378634847, -0.2877396118659489, 2.8296886054968065]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.10191929265210367, 0.1394339511260838, 0.1882476988351069]
  pose: [0.4961687283753423, 0.08250572993273686, -2.5392000168893585]
  mass: 0.37660351980705375
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.0780201153414694, 0.13945462999085123, 0.18429137240979288]
  pose: [0.5260660216596198, -0.14174800914261348, -2.7830259114185614]
  mass: 0.5476701486909553
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.11423344297318415, 0.1336381566636412, 0.1623375099991678]
  pose: [0.6292995721113758, 0.2770086127190329, -1.2893695514240564]
  mass: 0.3677083082547514
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.05051297065612846, 0.10123124513448008]
  pose: [0.6563421202426878, -0.20972388977083523, -0.13140057657472504]
  mass: 0.6134320953772081
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.10631588276082134, 0.07211148035474971, 0.19741497255102441]
  pose: [0.4325571495881473, -0.19858668632200838, -0.8586648105710735]
  mass: 0.7201524476557797
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: can6
  shape: cylinder
  size: [0.0361476257375611, 0.10429355444372847]
  pose: [0.6506476058551791, 0.16771668173160814, 1.2815420129467663]
  mass: 0.693977962548989
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
