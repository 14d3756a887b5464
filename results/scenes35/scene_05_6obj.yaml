format: rearrangement-scene/1
name: scene_05_6obj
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
  pose: [0.6255588552854098, -0.06118994704616021, 2.7557261585482813]
  mass: 0.3
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#2ca02c'
- name: box1
  shape: box
  size: [0.10758508615231631, 0.05155801831199141, 0.11542637238946651]
  pose: [0.323824589151316, -0.08604069204705034, -3.0703695819007173]
  mass: 0.49766652652127624
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#1f77b4'
- name: can2
  shape: cylinder
  size: [0.051333839733580314, 0.11550038302597075]
  pose: [0.5915380779817588, 0.14020562934969616, 2.477623538602206]
  mass: 0.5200025759496114
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#d62728'
- name: box3
  shape: box
  size: [0.06999944637418859, 0.08544424032388069, 0.12183771628033518]
  pose: [0.3798390680552536, -0.31162017374089923, -1.4797933805388568]
  mass: 0.6824182671186493
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#7f7f7f'
- name: can4
  shape: cylinder
  size: [0.0466737769481628, 0.16339491754852364]
  pose: [0.30070091995970305, 0.00719744215265089, 1.673941192574513]
  mass: 0.3876704786467936
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#ff7f0e'
- name: box5
  shape: box
  size: [0.11893161820740794, 0.1196299027390889, 0.1271233588151306]
  pose: [0.6662849563868498, -0.25688643611155004, 2.793667462645205]
  mass: 0.7801350043278807
  friction: 0.4
  contact_friction: 0.3
  pressure: uniform
  color: '#9467bd'
goal:
  object: target
  position: [0.32, -0.22]
  radius: 0.1
