"""skills layer: the robot's skills bound to its world through the Mind's systems.

- :mod:`.reach`: Reach, the PMP arm (+ tool) model driving the arm in either world
  (``reach(gd, target, tool="held", orientation=None, ...) -> ReachResult``; ``release``;
  ``held_tool``: the held stick as a PMP tool).
"""
