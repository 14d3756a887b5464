format: rearrangement-scene/1
name: scene_33_6obj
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
  pose: [0.4674052817206086, -0.06782763822973398, 2.391043093593799]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.040890815101280654, 0.18798227121762295]
  pose: [0.5830868675254893, -0.1433536807630727, 2.033536116070473]
  mass: 0.763455535639632
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: box2
  shape: box
  size: [0.11930846801606654, 0.06636832776455391, 0.15002652381815884]
  pose: [0.49735523062989134, -0.30131626603747064, -1.6750713068408876]
  mass: 0.7202014461698736
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.0450527416585678, 0.10102305273645812]
  pose: [0.4322766126593946, 0.1466878997128923, 2.4526187198547964]
  mass: 0.2878815967057677
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.11977102127355012, 0.11448017908482631, 0.15142243938440242]
  pose: [0.5816121605545211, 0.034992484065619334, 0.43937387939303774]
  mass: 0.32358543264022327
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.07604355008837092, 0.06975096091953904, 0.14044937989895223]
  pose: [0.5195439460850337, 0.17356541207732112, 1.98118223252688]
  mass: 0.6580140116182128
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
