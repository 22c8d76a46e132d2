"""PMP reaching against Drake's InverseKinematics, side by side on equal work: the same targets,
the same starts, the same success test.

- **Targets**: FK of joint vectors drawn uniformly inside the joint limits: the whole reachable
  set of the TCP, the region near the pan axis included (``katana.random_reachable_targets``
  leaves out hand or tip within ``MIN_TARGET_RADIUS`` = 0.2 m of it, where the PMP is known to
  fail). Every figure is also reported on the two parts, ``*_near_axis`` (within 0.2 m) and
  ``*_off_axis`` (the old benchmark's set), and the failures are counted.
- **Starts**: both methods start at ``katana.HOME`` and, for the targets they did not reach from
  it (each by its own signal: the PMP's stop rule, the solver's success), once more at
  ``katana.HOME_FOLDED``: the PMP by ``reach(..., retry_from=[HOME_FOLDED])``, Drake IK with it
  as its second initial guess. Both get the retry because it is what ``reach`` offers and
  giving it to one method only would measure the starts, not the methods.
  ``*_success_from_home`` is each method's success from HOME alone, which is exactly what the
  "neither" protocol would give (the first attempt is the same, deterministic) and what the
  robot uses today (imagination and the skills call ``reach`` from HOME, no retry).
- **Success**, for both: the FK error of the final joint vector ≤ ``TOLERANCE`` = 1 mm (and, for
  IK, the solver reporting success). What each is given to aim at: the PMP its own stop rule,
  ‖x_T − x‖ ≤ 1 mm (``PMPParams.tolerance``); IK a position box of half-width 0.5 mm per axis
  on the TCP (``IK_BOX_HALF``), inside the 1 mm ball with room for the solver's constraint
  tolerance, so every feasible answer is a success.
- **Drake IK as a Drake user runs many targets**: ONE ``InverseKinematics`` program, its
  position constraint's bounds moved to each target (``PositionConstraint.set_bounds``), solved
  by one solver object (``ChooseBestSolver``: SNOPT, what ``Solve`` picks) with the start as
  the initial guess, ``solver.Solve(prog, q0)``. ``ik_new_program_ms`` is the old benchmark's
  way (a new program a target) on the same targets and starts, for the record.
- PMP single: :func:`~gnosys_drake.pmp.relaxation.reach` once per target; PMP batched: one
  :func:`reach` over all targets (vectorized). PMP single, IK and the new-program IK run in
  turn in blocks of ``BLOCK`` targets (the same machine load for all three).

The PMP runs the compiled (numba) relaxation kernel when numba is available; its first-call
compile (or cache load) is timed apart as ``pmp_compile_s`` (``pmp_compile_cached``: loaded from
numba's on-disk cache), never inside the per-target times. Times are milliseconds per target,
retries included.
"""

from __future__ import annotations

import time

import numpy as np

from gnosys_drake.pmp import _kernel
from gnosys_drake.pmp.katana import HOME, HOME_FOLDED, MIN_TARGET_RADIUS, katana_chain
from gnosys_drake.pmp.plant import katana_plant
from gnosys_drake.pmp.relaxation import PMPParams, reach

TOLERANCE = 1e-3  # m: success for both methods
# IK's box: half-width 0.5 mm per axis, its corners 0.87 mm away. The largest box inside the 1 mm
# ball (1/√3 mm) is no good: SNOPT stops at the first feasible point, often a corner, within its
# constraint tolerance of it (FK error 1.000001 mm: 12 of 50 solver successes failed the test).
IK_BOX_HALF = 0.5e-3
BLOCK = 25  # targets each one-target method runs in turn (see run)


class ReusedIK:
    """One Drake ``InverseKinematics`` program for every target: a position box on the TCP whose
    bounds :meth:`solve` moves to each target, one solver object, the start as initial guess."""

    def __init__(self, kp, half: float = IK_BOX_HALF):
        from pydrake.multibody.inverse_kinematics import InverseKinematics
        from pydrake.solvers import ChooseBestSolver, MakeSolver

        self.kp, self.half = kp, half
        ik = InverseKinematics(kp.plant, kp.context)
        # The bounds are placeholders: solve() sets them to each target's box.
        self.position = ik.AddPositionConstraint(kp.tcp, np.zeros(3), kp.base, -np.ones(3), np.ones(3)).evaluator()
        self.prog, self.q = ik.prog(), ik.q()
        self.solver = MakeSolver(ChooseBestSolver(self.prog))

    def solve(self, target, q_start) -> tuple[bool, np.ndarray]:
        """(solver success, the arm's 5 joint angles) for ``target`` from ``q_start``."""
        self.position.set_bounds(target - self.half, target + self.half)
        result = self.solver.Solve(self.prog, self.kp.full_q(q_start), None)
        return result.is_success(), result.GetSolution(self.q)[self.kp.arm_indices]


def new_program_ik(kp, target, q_start, half: float = IK_BOX_HALF) -> tuple[bool, np.ndarray]:
    """The old benchmark's IK: a new program for the target, ``Solve`` from ``q_start``."""
    from pydrake.multibody.inverse_kinematics import InverseKinematics
    from pydrake.solvers import Solve

    ik = InverseKinematics(kp.plant, kp.context)
    ik.AddPositionConstraint(kp.tcp, np.zeros(3), kp.base, target - half, target + half)
    result = Solve(ik.prog(), kp.full_q(q_start))
    return result.is_success(), result.GetSolution(ik.q())[kp.arm_indices]


def ik_reach(solve, target, starts) -> tuple[np.ndarray, int, bool]:
    """IK from each of ``starts`` in turn until the solver reports success (the box is inside the
    1 mm ball, so its success is its own "reached", as the PMP's stop rule is the PMP's):
    (joint angles, index of the start used, solver success). The FK test is applied afterwards,
    outside the timing, to both methods alike."""
    for k, q0 in enumerate(starts):
        ok, q = solve(target, q0)
        if ok:
            return q, k, True
    return q, len(starts) - 1, False


def whole_reachable_targets(rng: np.random.Generator, count: int, chain) -> np.ndarray:
    """``count`` TCP targets: FK of joint vectors uniform inside the limits (no region left out)."""
    return chain.point(chain.random_configurations(rng, count))


def _rates(ok, near) -> dict:
    return {
        "": float(np.mean(ok)),
        "_near_axis": float(np.mean(ok[near])) if near.any() else None,
        "_off_axis": float(np.mean(ok[~near])) if (~near).any() else None,
    }


def run(quick: bool = False, seed: int = 20110503) -> dict:
    if PMPParams().tolerance != TOLERANCE:
        raise RuntimeError(f"the PMP's tolerance {PMPParams().tolerance} m is not the benchmark's {TOLERANCE} m")
    count = 50 if quick else 1000
    chain = katana_chain()
    targets = whole_reachable_targets(np.random.default_rng(seed), count, chain)
    near = np.hypot(targets[:, 0], targets[:, 1]) < MIN_TARGET_RADIUS  # (no tool: tip = hand)
    starts = [HOME, HOME_FOLDED]
    retry = starts[1:]

    # Warm-up outside the timed regions: the first call compiles the numba kernel (or, with its
    # cache under __pycache__ from an earlier process, loads it); that time is reported on its own.
    t0 = time.perf_counter()
    reach(chain, HOME, targets[:2], retry_from=retry)
    t_compile = time.perf_counter() - t0
    compile_cached = bool(_kernel.HAVE_NUMBA and sum(_kernel.relax_batch.stats.cache_hits.values()) > 0)
    reach(chain, HOME, targets[0], retry_from=retry)

    t0 = time.perf_counter()
    batched = reach(chain, HOME, targets, retry_from=retry)
    t_batched = time.perf_counter() - t0  # one call: nothing to interleave it with

    kp = katana_plant()
    ik = ReusedIK(kp)
    ik_reach(ik.solve, targets[0], starts)  # warm-up: the solver's first call

    def fresh(target, q0):
        return new_program_ik(kp, target, q0)

    # In blocks of BLOCK targets, the three one-target methods in turn, so that all see the same
    # load from the other processes sharing the machine (it changes over seconds). Not target by
    # target: a SNOPT solve between two PMP reaches leaves the PMP's kernel cold in the caches
    # (measured: PMP single 0.30-0.40 ms a target interleaved one by one, 0.19-0.20 in blocks).
    single, ik_runs, fresh_runs = [], [], []
    t_single = t_ik = t_fresh = 0.0
    for b in range(0, count, BLOCK):
        block = targets[b : b + BLOCK]
        t0 = time.perf_counter()
        single += [reach(chain, HOME, x, retry_from=retry) for x in block]
        t1 = time.perf_counter()
        ik_runs += [ik_reach(ik.solve, x, starts) for x in block]
        t2 = time.perf_counter()
        fresh_runs += [ik_reach(fresh, x, starts) for x in block]
        t3 = time.perf_counter()
        t_single, t_ik, t_fresh = t_single + (t1 - t0), t_ik + (t2 - t1), t_fresh + (t3 - t2)

    # Both methods' success by the same test: the FK error of the final joint vector.
    pmp_err = np.linalg.norm(chain.point(batched.q) - targets, axis=1)
    single_err = np.linalg.norm(chain.point(np.vstack([r.q for r in single])) - targets, axis=1)
    pmp_ok = (pmp_err <= TOLERANCE) & (single_err <= TOLERANCE)
    pmp_home = pmp_ok & np.all(batched.start == HOME, axis=1)

    def judged(runs):
        err = np.linalg.norm(chain.point(np.array([q for q, _, _ in runs])) - targets, axis=1)
        ok = np.array([solved for _, _, solved in runs]) & (err <= TOLERANCE)
        return err, ok, ok & (np.array([k for _, k, _ in runs]) == 0)

    ik_err, ik_ok, ik_home = judged(ik_runs)
    _, fresh_ok, _ = judged(fresh_runs)

    out = {
        "targets": int(count),
        "targets_near_axis": int(near.sum()),
        "near_axis_radius_m": MIN_TARGET_RADIUS,
        "starts": "HOME, then HOME_FOLDED for the targets not reached from HOME (both methods)",
        "success_test": f"FK error <= {1e3 * TOLERANCE:g} mm (IK: and solver success), both methods",
        "pmp_aim": f"stop rule |x_T - x| <= {1e3 * TOLERANCE:g} mm",
        "ik_aim": f"position box of half-width {1e3 * IK_BOX_HALF:.3f} mm per axis "
        f"(corners at {1e3 * IK_BOX_HALF * 3**0.5:.2f} mm)",
        "ik_solver": ik.solver.solver_id().name(),
    }
    for name, ok, home in (("pmp", pmp_ok, pmp_home), ("ik", ik_ok, ik_home)):
        for suffix, rate in _rates(ok, near).items():
            out[f"{name}_success{suffix}"] = rate
        out[f"{name}_success_from_home"] = float(np.mean(home))
        out[f"{name}_failures"] = int((~ok).sum())
        out[f"{name}_failures_near_axis"] = int((~ok & near).sum())
    ok_err = np.r_[pmp_err[pmp_ok], single_err[pmp_ok]]
    out.update(
        {
            "both_fail": int((~pmp_ok & ~ik_ok).sum()),
            "pmp_max_error_mm": float(1e3 * ok_err.max()) if ok_err.size else None,  # over its successes
            "ik_max_error_mm": float(1e3 * ik_err[ik_ok].max()) if ik_ok.any() else None,
            "pmp_single_ms": 1e3 * t_single / count,
            "pmp_batched_ms": 1e3 * t_batched / count,
            "ik_ms": 1e3 * t_ik / count,
            "ik_new_program_ms": 1e3 * t_fresh / count,
            "ik_new_program_success": float(np.mean(fresh_ok)),
            # Retried: not reached from HOME, so started again at HOME_FOLDED.
            "pmp_retried": int((~pmp_home).sum()),
            "ik_retried": int((~ik_home).sum()),
            "pmp_compiled": bool(_kernel.HAVE_NUMBA),
            "pmp_compile_s": float(t_compile),
            "pmp_compile_cached": compile_cached,
        }
    )
    return {"pmp": out}


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(run(quick="--quick" in sys.argv), indent=2))
