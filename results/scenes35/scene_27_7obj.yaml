format: rearrangement-scene/1
name: scene_27_7obj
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
  pose: [0.3104244787102921, 0.04985810724633233, 1.488626013081105]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.04403441770965321, 0.16904463798236424]
  pose: [0.31839619952234666, 0.18166224698861078, -1.1354690881007183]
  mass: 0.3245213320724466
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.09948051973929163, 0.11483357158885286, 0.14245733202797486]
  pose: [0.6833480079734451, -0.07477593510957581, 0.8926830022927277]
  mass: 0.7779550738648124
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.04276521572007409, 0.10849640869580499]
  pose: [0.5069407782223374, 0.20728284108883954, 2.2893236470421794]
  mass: 0.5520171325942768
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.05491142228315647, 0.15275295569626315]
  pose: [0.6363898181445109, 0.2918677541901409, 1.6252990562818885]
  mass: 0.7554451717574124
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.10644507242552079, 0.05492812433147634, 0.16731409167522526]
  pose: [0.6202164866926991, -0.3171969575944942, 2.783614247788038]
  mass: 0.5832463446043764
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: can6
  shape: cylinder
  size: [0.03951620889317226, 0.19928533823092212]
  pose: [0.452762100436735, 0.30512062812229146, 2.0223251090557293]
  mass: 0.7231795242935883
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
