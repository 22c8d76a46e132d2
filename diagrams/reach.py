"""PMP reaching with and without a stick: controlled-point paths and the bell-shaped,
minimum-jerk joint-speed profiles (EQUATIONS.md §1, 17.6-17.8).

    python diagrams/reach.py [--quick] [--out DIR]      → DIR/pmp_reaching.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gnosys_drake.pmp.katana import HOME, katana_chain  # noqa: E402
from gnosys_drake.pmp.kinematics import Tool  # noqa: E402
from gnosys_drake.pmp.relaxation import PMPParams, joint_trajectory  # noqa: E402

TARGETS = np.array([[0.35, 0.25, 0.3], [0.3, -0.3, 0.15], [-0.2, 0.4, 0.45], [0.45, 0.0, 0.6]])


def make_figure(quick: bool = False):
    chain = katana_chain()
    params = PMPParams(samples=20 if quick else 100)
    targets = TARGETS[:2] if quick else TARGETS
    cases = [("hand", None), ("stick 0.3 m", Tool.stick(0.3, grasp_from_tip=0.3))]
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for col, (label, tool) in enumerate(cases):
        ax_path, ax_speed = axes[0, col], axes[1, col]
        for x_t in targets:
            tr = joint_trajectory(chain, HOME, x_t, tool=tool, params=params)
            ax_path.plot(tr.x[:, 0], tr.x[:, 1], "-", lw=1.5)
            ax_path.plot(*x_t[:2], "kx")
            speed = np.abs(tr.velocities())
            ax_speed.plot(tr.t, speed, lw=1)
        ax_path.set(title=f"controlled point ({label}), top view", xlabel="x (m)", ylabel="y (m)", aspect="equal")
        ax_speed.set(title=f"joint speeds |q̇ᵢ(t)| ({label})", xlabel="t (s)", ylabel="rad/s")
    fig.tight_layout()
    return fig


def main(argv=None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer targets and samples")
    parser.add_argument("--out", type=Path, default=Path("out/diagrams"))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "pmp_reaching.png"
    make_figure(args.quick).savefig(path, dpi=80 if args.quick else 120)
    print(path)
    return path


if __name__ == "__main__":
    main()
