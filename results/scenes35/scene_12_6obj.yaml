format: rearrangement-scene/1
name: scene_12_6obj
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
  pose: [0.5405604171675213, -0.021303828654006096, 2.2905957984948984]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: can1
  shape: cylinder
  size: [0.04128738215598993, 0.16691174707971784]
  pose: [0.29513970787515215, -0.23733904848915277, -2.820938246258869]
  mass: 0.2911013678482621
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.041474393299399274, 0.13582553534321876]
  pose: [0.3656168733919243, -0.09825183344734478, -2.091168327884918]
  mass: 0.7520159716065578
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: can3
  shape: cylinder
  size: [0.045494124246551096, 0.11335586959787652]
  pose: [0.6564999802554303, -0.133458134218861, -0.8638224190717825]
  mass: 0.5574949682152459
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.03139626711406163, 0.14355918754918592]
  pose: [0.7162893138317987, 0.14031327074946254, 0.002359693852578282]
  mass: 0.4214367189748947
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.118990030083872, 0.06915583565961332, 0.18792455425713317]
  pose: [0.4470108275800121, -0.3236279427822675, 3.118418779877988]
  mass: 0.7506194109807263
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
