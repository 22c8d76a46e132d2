"""robot layer: what the robot is and knows below its deliberation, which learning/ and mind/ both
build on: the memory store (``memory.py``), what it perceives of an object (``perceived.py``) and
knows of joining (``affordance.py``), its perception filter, and the Mind diagram (``mind.py``: the
PMP and the settable commands; ``command_source.py``, the plain commands) that every diagram wires
to a World."""
