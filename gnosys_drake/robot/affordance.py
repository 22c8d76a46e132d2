"""The coupling affordance: which perceived features predict that two objects join end to end.

The robot keeps every informative trial of putting two objects' ends together — the perceived
features of both (:mod:`gnosys_drake.robot.perceived`) and whether they came up together — from
play (learning/play.py) and from acting (a couple the executive planned, mind/solve.py). From
them it learns:

* for each feature, the *evidence*: the trials sorted by whether both objects, one or neither had
  it, and how many of each joined;
* a feature *predicts* joining when every trial in which both objects had it joined, no trial
  without both having it joined, and the trials include a join and a failure to join (else
  nothing can be told apart);
* the *rule* is the conjunction of the predicting features: when several predict (the blue
  sticks were also the only 0.30 m ones), the trials cannot tell them apart, and the robot joins
  only pairs that both have all of them. No predicting feature: no rule, nothing is joined.

A failure to join of a pair that has every feature of the rule refutes each of them (a both-have-
it trial that did not join), so the rule is contradicted and empties: what the world showed is
kept as evidence, and the executive plans without joining.

In the memory (section ``affordances``; flat fixed-shape arrays) the trials are ``held`` and
``other`` (trials × features, int8 0/1, the columns named by the parameter ``features``),
``joined`` (int8) and ``source`` (int8: 0 play, 1 acting), with ``evidence`` (features × 3 × 2).
"""

from __future__ import annotations

import numpy as np

from .perceived import features as perceived_features

CATEGORIES = ("both", "one", "neither")
PLAY, ACTING = 0, 1


class JoinAffordance:
    """What the robot found about joining: its trials and the rule they support (module doc)."""

    def __init__(self, trials=(), told_rule: list | None = None):
        # trials: (features of one object, features of the other, joined, source)
        self.trials: list[tuple[frozenset, frozenset, bool, int]] = [
            (frozenset(a), frozenset(b), bool(j), int(s)) for a, b, j, s in trials
        ]
        # A memory learnt before play kept its trials names a rule only (its ``joins``).
        self.told_rule = None if told_rule is None else sorted(told_rule)

    # -- learning -----------------------------------------------------------------------------

    def add(self, a, b, joined: bool, source: int = PLAY) -> None:
        """One informative trial with the objects ``a`` and ``b`` (ObjectSpecs: seen, not read)."""
        self.trials.append((perceived_features(a), perceived_features(b), bool(joined), int(source)))

    def feature_names(self) -> list[str]:
        return sorted(set().union(*(a | b for a, b, _, _ in self.trials))) if self.trials else []

    def evidence(self) -> np.ndarray:
        """(features, 3: both / one / neither has it, 2: trials, joins), in ``feature_names`` order."""
        names = self.feature_names()
        ev = np.zeros((len(names), 3, 2), np.int64)
        for a, b, joined, _ in self.trials:
            for i, f in enumerate(names):
                k = 2 - ((f in a) + (f in b))  # both → 0, one → 1, neither → 2
                ev[i, k, 0] += 1
                ev[i, k, 1] += int(joined)
        return ev

    def predicting(self) -> list[str]:
        """The features that predict joining (module doc), sorted."""
        joins = sum(j for _, _, j, _ in self.trials)
        if not joins or joins == len(self.trials):
            return []
        ev = self.evidence()
        return [
            f
            for i, f in enumerate(self.feature_names())
            if ev[i, 0, 0] > 0 and ev[i, 0, 1] == ev[i, 0, 0] and ev[i, 1, 1] + ev[i, 2, 1] == 0
        ]

    def rule(self) -> list[str]:
        """The conjunction of features a pair must both have to be expected to join; [] none."""
        if not self.trials and self.told_rule is not None:
            return list(self.told_rule)
        return self.predicting()

    @property
    def has_evidence(self) -> bool:
        return bool(self.trials) or self.told_rule is not None

    def contradicted(self) -> int:
        """How many joins planned while acting the world refused."""
        return sum(1 for _, _, j, s in self.trials if s == ACTING and not j)

    # -- use ----------------------------------------------------------------------------------

    def expects_join(self, a, b) -> bool:
        """Whether the robot expects the objects ``a`` and ``b`` to join: both have every feature
        of the rule (and there is one)."""
        rule = set(self.rule())
        return bool(rule) and rule <= perceived_features(a) and rule <= perceived_features(b)

    # -- memory -------------------------------------------------------------------------------

    def section(self) -> tuple[dict, dict]:
        """Arrays and parameters for ``Memory.put("affordances", ...)`` (module doc)."""
        names = self.feature_names()
        n, f = len(self.trials), len(names)
        held, other = np.zeros((n, f), np.int8), np.zeros((n, f), np.int8)
        for t, (a, b, _, _) in enumerate(self.trials):
            held[t] = [name in a for name in names]
            other[t] = [name in b for name in names]
        ev = self.evidence()
        arrays = {
            "held": held,
            "other": other,
            "joined": np.array([j for _, _, j, _ in self.trials], np.int8),
            "source": np.array([s for _, _, _, s in self.trials], np.int8),
            "evidence": ev,
        }
        params = {
            "joins": self.rule(),
            "predicting": self.predicting(),
            "features": names,
            "informative_trials": n,
            "joins_observed": int(arrays["joined"].sum()),
            "contradicted": self.contradicted(),
            # feature -> {both|one|neither: [trials, joins]} (the evidence, readable in memory.json)
            "evidence": {
                name: {c: [int(ev[i, k, 0]), int(ev[i, k, 1])] for k, c in enumerate(CATEGORIES)}
                for i, name in enumerate(names)
            },
        }
        return arrays, params

    @classmethod
    def from_section(cls, section) -> "JoinAffordance":
        """From a memory's ``affordances`` section (one learnt before the trials were kept gives
        its ``joins`` as a rule without evidence)."""
        arrays, params = section.arrays, section.params
        if "held" not in arrays:
            return cls(told_rule=list(params.get("joins", [])))
        names = list(params.get("features", []))
        held, other = np.asarray(arrays["held"]), np.asarray(arrays["other"])
        if held.shape != other.shape or held.ndim != 2 or held.shape[1] != len(names):
            raise ValueError(
                f"the memory's affordances: trials of shape {held.shape} and {other.shape} for {len(names)} features"
            )
        trials = [
            (
                frozenset(n for n, v in zip(names, held[t]) if v),
                frozenset(n for n, v in zip(names, other[t]) if v),
                bool(arrays["joined"][t]),
                int(arrays["source"][t]),
            )
            for t in range(held.shape[0])
        ]
        return cls(trials)

    @classmethod
    def from_memory(cls, memory) -> "JoinAffordance":
        """The memory's affordance; a robot that never played has no trials and no rule."""
        return cls.from_section(memory.get("affordances")) if "affordances" in memory else cls()
