"""SDFormat for the parts of the playground whose shape a scenario sets.

The KATANA arm and the mobile base are fixed models shipped in ``models/sdf/``. The enclosure,
the table (whose groove has trap holes where the scenario puts them) and the objects (balls,
sticks of any length, cylinders) are written here as SDFormat text from the scenario's numbers,
then parsed by Drake like any other model (see docs/decisions.md, "Generated SDF").

The table is a solid block: a pedestal up to the bottom of the trap pits, two side slabs up to
the top surface, two end lips that close the groove, and groove-floor segments between the
traps. A trap is the gap between two floor segments; a ball over it drops into the pit and
stays there, below the groove floor.
"""

from __future__ import annotations

from xml.sax.saxutils import escape

from pydrake.multibody.tree import UnitInertia

from .scenario import ObjectSpec, Obstacle, Playground, Scenario, Table

# Coulomb friction (static = dynamic) of the playground's surfaces and objects.
SURFACE_FRICTION = 0.4
OBJECT_FRICTION = 0.5


def _fmt(*values: float) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def _box(
    name: str, center, size, rgba, collide: bool = True, friction: float = SURFACE_FRICTION, visual: bool = True
) -> str:
    geometry = f"<geometry><box><size>{_fmt(*size)}</size></box></geometry>"
    pose = f"<pose>{_fmt(*center)} 0 0 0</pose>"
    visual = (
        f'<visual name="{name}_visual">{pose}{geometry}<material><diffuse>{_fmt(*rgba)}</diffuse></material></visual>'
        if visual
        else ""
    )
    if not collide:
        return visual
    collision = (
        f'<collision name="{name}_collision">{pose}{geometry}'
        f"<surface><friction><ode><mu>{friction}</mu><mu2>{friction}</mu2></ode></friction></surface></collision>"
    )
    return visual + collision


def _model(name: str, links: str, static: bool, pose=(0.0, 0.0, 0.0)) -> str:
    return (
        '<?xml version="1.0"?>\n<sdf version="1.9">\n'
        f'<model name="{escape(name)}"><static>{"true" if static else "false"}</static>'
        f"<pose>{_fmt(*pose)} 0 0 0</pose>\n{links}\n</model>\n</sdf>\n"
    )


TABLE_RGBA = (0.72, 0.55, 0.36, 1.0)
GROOVE_RGBA = (0.55, 0.40, 0.26, 1.0)
PIT_RGBA = (0.08, 0.08, 0.08, 1.0)
EDGE_STRIP = 0.02  # m: the width of the table top's strips along the groove's lips and the edges
WALL_RGBA = (0.85, 0.85, 0.8, 1.0)
FLOOR_RGBA = (0.6, 0.65, 0.6, 1.0)


def table_sdf(table: Table, trap_intervals: list[tuple[float, float]], strips: bool = True) -> str:
    """The table as a static model, its link frame at the table's centre on the floor.

    ``trap_intervals`` are the traps' (x_min, x_max) in the table frame along the groove.
    ``strips``: each side slab as three strips for the objects and the arm, and once more as one
    box for the robot's chassis (below); without them (the base world, which has no objects and
    no arm) each side slab is one box.
    """
    L, W, H = table.length, table.width, table.height
    gw, floor_z = table.groove_width, table.groove_floor_z
    bottom = floor_z - table.trap_depth
    parts = [_box("pedestal", (0, 0, bottom / 2), (L, W, bottom), TABLE_RGBA)]
    slab_w = (W - gw) / 2
    slab_h = H - bottom
    whole = []
    for side, sign in (("left", 1.0), ("right", -1.0)):
        centre, size = (0, sign * (gw / 2 + slab_w / 2), bottom + slab_h / 2), (L, slab_w, slab_h)
        if not strips:
            parts.append(_box(f"slab_{side}", centre, size, TABLE_RGBA))
            continue
        # The slab as three boxes along y: a strip at the groove's lip, the middle, a strip at the
        # table's edge. Point contact gives one point per pair of geometries, so a stick lying
        # across both edges of one slab (tip in the groove, back over the table's edge) is held
        # at one edge and sinks into the other (8.8 mm measured); with the edges in boxes of
        # their own each has its own contact (docs/decisions.md, "Full contact geometry of
        # tools"). The chassis meets the slab as one box, the same volume (added last, collision
        # only): the world filters the strips against the chassis and the one box against
        # everything else (world/plant.py ``filter_table_strips``). A chassis corner centimetres
        # into the table at a bump touched the middle strip, a contact 2 cm inside the table's
        # face that one box does not make (docs/decisions.md, "The chassis and the strips").
        strip = min(EDGE_STRIP, slab_w / 3)
        inner = gw / 2
        for piece, width in (("lip", strip), ("middle", slab_w - 2 * strip), ("edge", strip)):
            centre_piece = (0, sign * (inner + width / 2), bottom + slab_h / 2)
            parts.append(_box(f"slab_{side}_{piece}", centre_piece, (L, width, slab_h), TABLE_RGBA))
            inner += width
        whole.append(_box(f"slab_{side}", centre, size, TABLE_RGBA, visual=False))
    for end, sign in (("minus", -1.0), ("plus", 1.0)):
        parts.append(
            _box(
                f"lip_{end}",
                (sign * (L / 2 - table.end_wall / 2), 0, bottom + slab_h / 2),
                (table.end_wall, gw, slab_h),
                TABLE_RGBA,
            )
        )
    # Groove floor between the traps.
    x0 = -table.groove_length / 2
    x1 = table.groove_length / 2
    cuts = sorted(trap_intervals)
    starts = [x0] + [b for _, b in cuts]
    ends = [a for a, _ in cuts] + [x1]
    floor_h = floor_z - bottom
    for i, (a, b) in enumerate(zip(starts, ends)):
        if b - a > 1e-6:
            parts.append(
                _box(f"groove_floor_{i}", ((a + b) / 2, 0, bottom + floor_h / 2), (b - a, gw, floor_h), GROOVE_RGBA)
            )
    for i, (a, b) in enumerate(cuts):
        parts.append(
            _box(f"trap_{i}_pit", ((a + b) / 2, 0, bottom + 0.001), (b - a, gw, 0.002), PIT_RGBA, collide=False)
        )
    parts += whole
    return _model("table", f'<link name="table">{"".join(parts)}</link>', static=True, pose=(*table.center, 0.0))


def enclosure_sdf(playground: Playground) -> str:
    """The floor and the four walls of the square enclosure, centred on the world origin."""
    s, t, h = playground.size, playground.wall_thickness, playground.wall_height
    parts = [_box("floor", (0, 0, -0.05), (s + 2.0, s + 2.0, 0.1), FLOOR_RGBA)]
    half = s / 2 - t / 2
    parts += [
        _box("wall_north", (0, half, h / 2), (s, t, h), WALL_RGBA),
        _box("wall_south", (0, -half, h / 2), (s, t, h), WALL_RGBA),
        _box("wall_east", (half, 0, h / 2), (t, s - 2 * t, h), WALL_RGBA),
        _box("wall_west", (-half, 0, h / 2), (t, s - 2 * t, h), WALL_RGBA),
    ]
    return _model("enclosure", f'<link name="enclosure">{"".join(parts)}</link>', static=True)


def obstacle_sdf(obstacle: Obstacle) -> str:
    """A static box standing on the floor (a scenario's ``obstacles``), named like it."""
    lx, ly, h = obstacle.size
    x, y = obstacle.center
    link = (
        f'<link name="{escape(obstacle.name)}">{_box(obstacle.name, (0, 0, h / 2), (lx, ly, h), obstacle.rgba)}</link>'
    )
    return (
        '<?xml version="1.0"?>\n<sdf version="1.9">\n'
        f'<model name="{escape(obstacle.name)}"><static>true</static>'
        f"<pose>{_fmt(x, y, 0.0)} 0 0 {obstacle.yaw:.9g}</pose>\n{link}\n</model>\n</sdf>\n"
    )


def _inertia(mass: float, unit: UnitInertia) -> str:
    """The SDF ``<inertia>`` of ``mass`` spread as Drake's unit inertia ``unit`` (about the centre)."""
    i = mass * unit.CopyToFullMatrix3()
    return (
        f"<inertia><ixx>{i[0, 0]:.9g}</ixx><iyy>{i[1, 1]:.9g}</iyy><izz>{i[2, 2]:.9g}</izz>"
        f"<ixy>{i[0, 1]:.9g}</ixy><ixz>{i[0, 2]:.9g}</ixz><iyz>{i[1, 2]:.9g}</iyz></inertia>"
    )


# Flat faces resting on flat faces (a stick lying on the table, a cylinder standing on the floor)
# get a single contact point from point contact, and the object slowly tips and sinks. Small
# support spheres at the corners of such faces, flush with them, give it a proper support
# polygon. The main shape touches the static surfaces as well, so a stick across the table's edge
# or sloping into the groove rests on the edge or the lip instead of passing through it
# (docs/decisions.md, "Contact", "Full contact geometry of tools").
SUPPORT_RADIUS = 0.002


def support_points(spec: ObjectSpec) -> list[tuple[float, float, float]]:
    """Centres of an object's support spheres in its frame (none for a ball)."""
    r = SUPPORT_RADIUS
    if spec.type == "stick":
        hx, h = spec.length / 2 - r, spec.thickness / 2 - r
        return [(sx * hx, sy * h, sz * h) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    if spec.type == "cylinder":
        import math

        rr, hz = spec.radius - r, spec.height / 2 - r
        return [
            (rr * math.cos(a), rr * math.sin(a), sz * hz) for a in (k * math.pi / 3 for k in range(6)) for sz in (-1, 1)
        ]
    return []


def object_sdf(spec: ObjectSpec) -> str:
    """One movable object; its body is named like the object, its frame at its centre.

    A stick lies along its body x axis; its magnetic ends (if any) are at x = ±length/2.
    """
    m = spec.mass
    if spec.type == "ball":
        r = spec.radius
        geometry = f"<geometry><sphere><radius>{r:.9g}</radius></sphere></geometry>"
        inertia = _inertia(m, UnitInertia.SolidSphere(r))
    elif spec.type == "cylinder":
        r, h = spec.radius, spec.height
        geometry = f"<geometry><cylinder><radius>{r:.9g}</radius><length>{h:.9g}</length></cylinder></geometry>"
        inertia = _inertia(m, UnitInertia.SolidCylinder(r, h, [0.0, 0.0, 1.0]))  # SDF cylinders stand along z
    else:
        L, t = spec.length, spec.thickness
        geometry = f"<geometry><box><size>{L:.9g} {t:.9g} {t:.9g}</size></box></geometry>"
        inertia = _inertia(m, UnitInertia.SolidBox(L, t, t))
    friction = (
        f"<surface><friction><ode><mu>{OBJECT_FRICTION}</mu><mu2>{OBJECT_FRICTION}</mu2></ode></friction></surface>"
    )

    extra = ""
    if spec.type == "stick" and spec.magnetic:
        # Dark caps mark the magnetic ends.
        for end, sign in (("minus", -1), ("plus", 1)):
            side = f"{spec.thickness * 1.02:.9g}"
            cap = f"<geometry><box><size>0.01 {side} {side}</size></box></geometry>"
            extra += (
                f'<visual name="magnet_{end}"><pose>{sign * (spec.length / 2 - 0.005):.9g} 0 0 0 0 0</pose>{cap}'
                "<material><diffuse>0.15 0.15 0.15 1</diffuse></material></visual>"
            )
    for k, p in enumerate(support_points(spec)):
        extra += (
            f'<collision name="support_{k}"><pose>{_fmt(*p)} 0 0 0</pose>'
            f"<geometry><sphere><radius>{SUPPORT_RADIUS}</radius></sphere></geometry>{friction}</collision>"
        )
    link = (
        f'<link name="{escape(spec.name)}"><inertial><mass>{m:.9g}</mass>{inertia}</inertial>'
        f'<visual name="visual">{geometry}<material><diffuse>{_fmt(*spec.rgba)}</diffuse></material></visual>'
        f'<collision name="collision">{geometry}{friction}</collision>{extra}</link>'
    )
    return _model(spec.name, link, static=False)


def trap_intervals_in_table_frame(scenario: Scenario) -> list[tuple[float, float]]:
    table = scenario.table
    out = []
    for trap in scenario.traps:
        cx = table.groove_x(trap.at) - table.center[0]
        out.append((cx - trap.length / 2, cx + trap.length / 2))
    return out
