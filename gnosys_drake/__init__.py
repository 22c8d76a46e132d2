"""gnosys_drake: the GNOSYS cognitive robot (Mohan, Morasso, Metta, Kasderidis, 2011) on Drake.

Layers (one folder each): ``world`` (scenario, models, physical and mental worlds),
``pmp`` (Passive Motion Paradigm), ``sms`` (sensorimotor spaces and value fields),
``skills`` (reach, move, push bound to the robot), ``mind`` (memory, executive),
``learning`` (developmental phases), ``viz`` (Meshcat and figures).
"""

__version__ = "0.1.0"
