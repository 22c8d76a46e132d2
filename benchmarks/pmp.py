"""PMP reaching against Drake's InverseKinematics, side by side on the same random reachable
targets from the same start (``katana.HOME``).

- PMP single: :func:`~gnosys_drake.pmp.relaxation.reach` called once per target;
- PMP batched: one :func:`reach` call over all targets (vectorized);
- Drake IK: ``InverseKinematics`` with a 0.1 mm position box on the TCP + ``Solve``, from the
  same start as initial guess.

The PMP runs the compiled (numba) relaxation kernel when numba is available; its first-call
compile (or cache load) is timed apart as ``pmp_compile_s`` (``pmp_compile_cached``: loaded from
numba's on-disk cache), never inside the per-target times. Times are milliseconds per target;
success means within 1 mm (PMP: status reached; IK: solver success and FK error ≤ 1 mm).
"""

from __future__ import annotations

import time

import numpy as np


def _ik_solve(kp, target, q_start, tol=1e-4):
    from pydrake.multibody.inverse_kinematics import InverseKinematics
    from pydrake.solvers import Solve

    ik = InverseKinematics(kp.plant, kp.context)
    ik.AddPositionConstraint(kp.tcp, np.zeros(3), kp.base, target - tol, target + tol)
    prog = ik.prog()
    result = Solve(prog, kp.full_q(q_start))
    return result.is_success(), result.GetSolution(ik.q())


def run(quick: bool = False, seed: int = 20110503) -> dict:
    from gnosys_drake.pmp import _kernel
    from gnosys_drake.pmp.katana import HOME, HOME_FOLDED, katana_chain, random_reachable_targets
    from gnosys_drake.pmp.plant import katana_plant
    from gnosys_drake.pmp.relaxation import reach

    count = 50 if quick else 1000
    rng = np.random.default_rng(seed)
    targets, _ = random_reachable_targets(rng, count)
    chain = katana_chain()
    retry = [HOME_FOLDED]

    # Warm-up outside the timed regions: the first call compiles the numba kernel (or, with its
    # cache under __pycache__ from an earlier process, loads it); that time is reported on its own.
    t0 = time.perf_counter()
    reach(chain, HOME, targets[:2], retry_from=retry)
    t_compile = time.perf_counter() - t0
    compile_cached = bool(_kernel.HAVE_NUMBA and sum(_kernel.relax_batch.stats.cache_hits.values()) > 0)
    reach(chain, HOME, targets[0], retry_from=retry)

    t0 = time.perf_counter()
    batched = reach(chain, HOME, targets, retry_from=retry)
    t_batched = time.perf_counter() - t0

    t0 = time.perf_counter()
    single = [reach(chain, HOME, x, retry_from=retry) for x in targets]
    t_single = time.perf_counter() - t0
    single_err = np.array([r.distance[0] for r in single])
    single_ok = np.array([bool(r.reached[0]) for r in single])

    kp = katana_plant()
    _ik_solve(kp, targets[0], HOME)
    ik_ok = np.zeros(count, dtype=bool)
    t0 = time.perf_counter()
    sols = [_ik_solve(kp, x, HOME) for x in targets]
    t_ik = time.perf_counter() - t0
    for k, (ok, q) in enumerate(sols):
        err = np.linalg.norm(chain.point(q[kp.arm_indices]) - targets[k])
        ik_ok[k] = ok and err <= 1e-3

    return {
        "pmp": {
            "targets": int(count),
            "pmp_success": float(np.mean(batched.reached & single_ok)),
            "ik_success": float(np.mean(ik_ok)),
            "pmp_max_error_mm": float(1e3 * max(batched.distance.max(), single_err.max())),
            "pmp_single_ms": 1e3 * t_single / count,
            "pmp_batched_ms": 1e3 * t_batched / count,
            "ik_ms": 1e3 * t_ik / count,
            "pmp_retried": int(np.sum(np.any(batched.start != HOME, axis=1))),
            "pmp_compiled": bool(_kernel.HAVE_NUMBA),
            "pmp_compile_s": float(t_compile),
            "pmp_compile_cached": compile_cached,
        }
    }


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run(quick="--quick" in sys.argv), indent=2))
