# Section 17.4.5, case 1: ball near 180 on the chapter's 0-300 scale, trap near 220. The default
# plan pushes right, into the trap; exploration follows, and what is learnt is "push left".
name: trap_case_1
description: Ball at 180/300, trap at 220/300.
seed: 11
traps:
  - {at: 0.733}
objects:
  - {name: green_ball, type: ball, color: green, place: groove, at: 0.6}
  - {name: blue_stick, type: stick, color: blue, length: 0.70, place: table, pose: [0.0, -0.45, 0.0]}
robot:
  pose: [0.0, -0.93, 1.5707963]
goal: {type: grasp, object: green_ball}
