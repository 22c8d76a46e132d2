# The chapter's open question: two traps with the ball between them. Pushing either way loses
# the ball, so the goal is impossible; the robot must say so, and why, before acting.
name: two_traps
description: Traps on both sides of the ball block both ends of the groove.
seed: 41
traps:
  - {at: 0.35}
  - {at: 0.70}
objects:
  - {name: green_ball, type: ball, color: green, place: groove, at: 0.5}
  - {name: blue_stick, type: stick, color: blue, length: 0.70, place: table, pose: [0.0, -0.45, 0.0]}
robot:
  pose: [0.0, -0.93, 1.5707963]
goal: {type: grasp, object: green_ball}
