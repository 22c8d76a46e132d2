# Push-Move-Reach (Fig. 17.14): the green ball in the middle of the groove is out of the hand's
# reach from every side; the blue stick lies in reach; one trap in the groove. The robot must
# grasp the stick, push the ball away from the trap to an end, walk there, reach and grasp.
name: push_move_reach
description: Grasp the green ball in the middle of the groove (Fig. 17.14).
seed: 7
traps:
  - {at: 0.75}
objects:
  - {name: green_ball, type: ball, color: green, place: groove, at: 0.5}
  - {name: blue_stick, type: stick, color: blue, length: 0.70, place: table, pose: [0.0, -0.45, 0.0]}
robot:
  pose: [0.0, -0.93, 1.5707963]
goal: {type: grasp, object: green_ball}
