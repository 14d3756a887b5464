format: rearrangement-scene/1
name: scene_20_7obj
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
  pose: [0.5389337105930506, -0.2517699113389516, 2.7846654260845956]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.09948051973929163, 0.11483357158885286, 0.14245733202797486]
  pose: [0.5398421648295536, 0.18185309085934764, 2.292323980958745]
  mass: 0.7779550738648124
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.04276521572007409, 0.10849640869580499]
  pose: [0.33681007341982844, 0.26027716661052913, -0.0334728423027979]
  mass: 0.5520171325942768
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.05491142228315647, 0.15275295569626315]
  pose: [0.3560316680410658, -0.2127128586647909, -2.9018437682081015]
  mass: 0.7554451717574124
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: box4
  shape: box
  size: [0.10644507242552079, 0.05492812433147634, 0.16731409167522526]
  pose: [0.46575047330211883, -0.06298386608435341, 2.3964118094192353]
  mass: 0.5832463446043764
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: can5
  shape: cylinder
  size: [0.03951620889317226, 0.19928533823092212]
  pose: [0.6198383669402839, 0.11119958951786857, -0.9827208751291643]
  mass: 0.7231795242935883
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
- name: box6
  shape: box
  size: [0.08936258438405408, 0.11632299695573345, 0.11973269992039111]
  pose: [0.561569822698125, -0.00033769516305354186, -0.6214518083083602]
  mass: 0.6362466852414581
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#8c564b'
goal:
  object: target
  position: [0.35, -0.22]
  radius: 0.1
