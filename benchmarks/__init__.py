"""Side-by-side benchmarks (``gnosys-drake bench NAME``): each module ``NAME.py`` has
``run(quick: bool = False) -> dict`` returning ``{NAME: {...}}``, measured against its anchor in
the same run and reported as ratios. Never timed assertions in tests."""
