"""Which pot is on which input, and which way each motor and pot turns, from how the
analog inputs respond when each motor of a joint winds its cable in a little. No ROS.

Winding a joint's upper motor in (+) raises both of its cables' tensions (the joint turns
until they balance), so both levers rise and the joint turns + (the lower motor: levers
rise, joint turns −). Per joint, every hypothesis — each motor's sign, which of its drives'
inputs carries each of its three pots and with which sign — is checked against the signs
of the four inputs' responses to its two motors, and the one that departs least from the
plan is taken (a reversed motor or pot, a pot on another input: one departure each; a pot
found nowhere: three). Both levers respond alike by physics, so which lever pot is which is
the plan's: it cannot be told by moving the motors (a load on the joint tells it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import dataclasses
import itertools

__all__ = ['JointPlan', 'JointDiagnosis', 'diagnose', 'locate_elsewhere', 'findings',
           'MISSING_COST']

#: What a pot found on no input costs a hypothesis (more than any single departure).
MISSING_COST = 3


@dataclasses.dataclass(frozen=True)
class JointPlan:
    """One joint as the plan wires it: its motors, its pots (levers upper, lower, then the
    joint) and the input each is planned on ('<drive>:<n>', '' unwired), and the inputs of
    its drives."""

    joint: str
    motors: tuple[str, str]                 # upper, lower
    pots: tuple[str, str, str]              # lever upper, lever lower, joint
    planned: Mapping[str, str]
    inputs: tuple[str, ...]


@dataclasses.dataclass(frozen=True)
class JointDiagnosis:
    """The least departing hypothesis. `found` pot -> input (None: on none of the joint's
    inputs); `ambiguous`: another hypothesis departs as little and differs in a motor's
    sign or where the joint pot is."""

    plan: JointPlan
    reversed_motors: tuple[str, ...]
    found: Mapping[str, str | None]
    reversed_pots: tuple[str, ...]
    unexplained: tuple[str, ...]
    departures: int
    ambiguous: bool

    @property
    def as_planned(self) -> bool:
        return self.departures == 0


def _sign(value: float, threshold: float) -> int:
    return 0 if abs(value) < threshold else (1 if value > 0 else -1)


def diagnose(plan: JointPlan, response_v: Mapping[str, tuple[float, float]],
             threshold_v: float) -> JointDiagnosis:
    """Args: the joint's plan; per input, its change [V] when the upper, then the lower
    motor wound in by the same small travel; the change that counts as a response."""
    observed = {i: (_sign(response_v[i][0], threshold_v), _sign(response_v[i][1], threshold_v))
                for i in plan.inputs}
    responding = [i for i in plan.inputs if observed[i] != (0, 0)]
    best: list[tuple[int, JointDiagnosis]] = []
    slots = [*plan.inputs, None]
    for s_u, s_l in itertools.product((1, -1), repeat=2):
        for where in itertools.product(slots, repeat=3):
            used = [w for w in where if w is not None]
            if len(set(used)) != len(used):
                continue
            hypothesis = _explain(plan, observed, responding, s_u, s_l, where)
            if hypothesis is not None:
                best.append((hypothesis.departures, hypothesis))
    best.sort(key=lambda pair: pair[0])
    lowest = best[0][1]
    rivals = [h for cost, h in best if cost == lowest.departures and (
        h.reversed_motors != lowest.reversed_motors or
        h.found[plan.pots[2]] != lowest.found[plan.pots[2]])]
    return dataclasses.replace(lowest, ambiguous=bool(rivals))


def _pattern(k: int, s_u: int, s_l: int) -> tuple[int, int]:
    """The response signs of pot k (lever upper, lower, joint) to the upper and the lower
    motor winding in, the motors' signs s_u, s_l: levers rise, the joint turns + then -."""
    return (s_u, s_l) if k < 2 else (s_u, -s_l)


def locate_elsewhere(diagnoses: Sequence[JointDiagnosis],
                     responses_v: Mapping[str, Mapping[str, tuple[float, float]]],
                     threshold_v: float) -> list[JointDiagnosis]:
    """Pots found on none of their joint's inputs, looked for on every other input no
    diagnosis explains: the one that responds to their joint's motors as they would (the
    largest response) is where they are (a pot on another joint's drive).

    Args:
        responses_v: per joint, every input's change [V] when its upper, then its lower
            motor wound in.
    """
    taken = {w for d in diagnoses for w in d.found.values() if w is not None}
    out = []
    for d in diagnoses:
        found, reversed_pots = dict(d.found), list(d.reversed_pots)
        s_u, s_l = (-1 if m in d.reversed_motors else 1 for m in d.plan.motors)
        for k, pot in enumerate(d.plan.pots):
            if found[pot] is not None:
                continue
            pattern = _pattern(k, s_u, s_l)
            best, size = None, 0.0
            for place, (u, low) in responses_v[d.plan.joint].items():
                signs = (_sign(u, threshold_v), _sign(low, threshold_v))
                if place in taken or signs not in (pattern, (-pattern[0], -pattern[1])):
                    continue
                if abs(u) + abs(low) > size:
                    best, size = place, abs(u) + abs(low)
            if best is not None:
                u, low = responses_v[d.plan.joint][best]
                found[pot] = best
                taken.add(best)
                if (_sign(u, threshold_v), _sign(low, threshold_v)) != pattern:
                    reversed_pots.append(pot)
        out.append(dataclasses.replace(d, found=found, reversed_pots=tuple(reversed_pots)))
    elsewhere = {w for d in out for w in d.found.values()}
    return [dataclasses.replace(d, unexplained=tuple(u for u in d.unexplained
                                                     if u not in elsewhere)) for d in out]


def _explain(plan: JointPlan, observed: Mapping[str, tuple[int, int]],
             responding: Sequence[str], s_u: int, s_l: int, where
             ) -> JointDiagnosis | None:
    """The hypothesis (motor signs, each pot's input), with the pot signs the responses
    need; None when no pot sign makes a pot's input respond as it does."""
    reversed_pots = []
    for k, (pot, place) in enumerate(zip(plan.pots, where, strict=True)):
        if place is None:
            continue
        pattern = _pattern(k, s_u, s_l)
        if observed[place] == pattern:
            continue
        if observed[place] == (-pattern[0], -pattern[1]):
            reversed_pots.append(pot)
            continue
        return None
    reversed_motors = tuple(m for m, s in zip(plan.motors, (s_u, s_l), strict=True) if s < 0)
    unexplained = tuple(i for i in responding if i not in where)
    moved = sum(place is not None and place != plan.planned.get(pot)
                for pot, place in zip(plan.pots, where, strict=True))
    missing = sum(place is None for place in where)
    departures = len(reversed_motors) + len(reversed_pots) + moved + \
        MISSING_COST * missing + len(unexplained)
    return JointDiagnosis(plan, reversed_motors, dict(zip(plan.pots, where, strict=True)),
                          tuple(reversed_pots), unexplained, departures, False)


def findings(d: JointDiagnosis) -> list:
    """The report's lines of one joint: each motor's direction, each pot's input and sign
    (`vsa_ros.epos4.survey.Finding`)."""
    from vsa_ros.epos4.survey import Finding
    p, out = d.plan, []
    unsure = ' (as likely: another explanation departs as little; check by hand)' \
        if d.ambiguous else ''
    for motor in p.motors:
        if motor in d.reversed_motors:
            out.append(Finding('fail', motor, f'turns against its encoder: winding in lowers '
                               f'the levers of {p.joint}: a reversed motor (swap its leads and '
                               f'encoder channels, or set its polarity in EPOS Studio){unsure}'))
        else:
            out.append(Finding('pass', motor, f'winding in raises the levers of {p.joint}, '
                               f'as its encoder counts{unsure}'))
    for k, pot in enumerate(p.pots):
        planned, found = p.planned.get(pot, ''), d.found[pot]
        alike = " (both levers respond alike: which is which is the plan's, not checked)" \
            if k < 2 else ''
        if found is None:
            out.append(Finding('fail', pot, f"on none of the inputs of {p.joint}'s drives "
                               f'(planned {planned or "unwired"}): unplugged, or on another '
                               'drive?'))
            continue
        where = f'on {found}' + (' as planned' if found == planned else
                                 f', not {planned or "unwired"} as planned')
        if found not in p.inputs:
            where += f' (a drive of another joint than {p.joint})'
        if found != planned and planned and found.split(':')[0] == planned.split(':')[0]:
            where += f' (swapped analog inputs on {found.split(":")[0]})'
        if pot in d.reversed_pots:
            out.append(Finding('fail', pot, f'{where}, reading backwards: a pot mounted the '
                               f'other way (negate its calibration){unsure}'))
        else:
            out.append(Finding('pass' if found == planned else 'fail', pot,
                               where + (alike if found == planned else '') + unsure))
    for place in d.unexplained:
        out.append(Finding('warn', place, f'follows the motors of {p.joint}, but no pot of it '
                           "is there: another joint's pot?"))
    return out
