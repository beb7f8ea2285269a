"""Robot bodies: the evolvable body plan (the GA's string of reals) and the fixed Khepera.

The body plan holds the four structural parameters of Lee 2000 (section 5.1) with their
bounds; lengths are in cm, times in s:

    parameter             bounds          source
    motor_time_constant   0.5 .. 2.5 s    paper
    wheel_radius          1.0 .. 3.0 cm   paper
    body_size             10 .. 25 cm     paper (diameter of the round body)
    wheel_base            8.0 cm .. body_size
                                          paper gives only wheel_base <= body_size; the 8 cm
                                          floor is our choice: two Mindstorms motors side by
                                          side put the wheels 10 studs (8 cm) apart at least

Sensors are not part of the body string: an evolved brain places them (``IR 0.97``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Mapping, Union

from circuitc.errors import CircuitcError
from circuitc.tree.validate import EVOLVED_BODY_RULES, KHEPERA_RULES, SensorRules
from sim.bodies import BODY_BOUNDS as SIM_BOUNDS

#: order of the genes in the body string, as the paper lists them
GENE_ORDER = ("motor_time_constant", "wheel_base", "wheel_radius", "body_size")

#: (low, high) of each gene; wheel_base is further capped by body_size. The simulator holds
#: the one table of bounds (it checks the bodies it builds); this is a view of it.
BOUNDS: Mapping[str, tuple[float, float]] = {g: (SIM_BOUNDS[g][1], SIM_BOUNDS[g][2]) for g in GENE_ORDER}

UNITS = {g: SIM_BOUNDS[g][0] for g in GENE_ORDER}


@dataclass(frozen=True)
class BodyPlan:
    """An evolvable round robot body (lengths in cm, time in s)."""

    motor_time_constant: float
    wheel_base: float
    wheel_radius: float
    body_size: float

    sensor_rules = EVOLVED_BODY_RULES
    name = "evolved body"

    def genes(self) -> tuple[float, ...]:
        """Return the body string P1..P4 in :data:`GENE_ORDER`."""
        return tuple(getattr(self, g) for g in GENE_ORDER)

    @staticmethod
    def from_genes(genes) -> "BodyPlan":
        """Build a body plan from a body string in :data:`GENE_ORDER` (not checked)."""
        return BodyPlan(**{g: float(v) for g, v in zip(GENE_ORDER, genes)})

    def as_dict(self) -> dict:
        """Return the body as the JSON object of the individual file."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class FixedBody:
    """A robot whose body cannot evolve (the Khepera): only its brain is evolved."""

    name: str

    @property
    def sensor_rules(self) -> SensorRules:
        """Which sensor terminals this body offers."""
        return KHEPERA_RULES

    def as_dict(self) -> str:
        """Return the body as it is written in an individual file (its name)."""
        return self.name


KHEPERA = FixedBody("khepera")
FIXED_BODIES = {"khepera": KHEPERA}

Body = Union[BodyPlan, FixedBody]

#: the body co-evolved with the paper's brain (Lee 2000, section 5.1)
PAPER_BODY = BodyPlan(motor_time_constant=0.68, wheel_base=10.53, wheel_radius=1.56, body_size=10.53)


def check_body_plan(plan: BodyPlan, where: str = "body") -> BodyPlan:
    """Return *plan* unchanged if every gene is finite and within bounds; raise otherwise.

    The error names the gene (``body.wheel_radius``) and the bound it breaks.
    """
    for gene in GENE_ORDER:
        value = getattr(plan, gene)
        low, high = BOUNDS[gene]
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
            raise CircuitcError(f"{where}.{gene}", f"must be a finite number, got {value!r}")
        if not (low <= value <= high):
            raise CircuitcError(f"{where}.{gene}", f"{value:g} {UNITS[gene]} is outside {low:g} .. {high:g} {UNITS[gene]}")
    if plan.wheel_base > plan.body_size:
        raise CircuitcError(f"{where}.wheel_base",
                            f"wheel base {plan.wheel_base:g} cm exceeds the body size {plan.body_size:g} cm")
    return plan


def body_from_json(value: object, where: str = "body") -> Body:
    """Read a body from its JSON form: a fixed body's name or an object of the four genes.

    Raises :class:`CircuitcError` naming the missing, unknown or out-of-range field.
    """
    if isinstance(value, str):
        if value in FIXED_BODIES:
            return FIXED_BODIES[value]
        raise CircuitcError(where, f"unknown fixed body {value!r} (known: {', '.join(FIXED_BODIES)})")
    if not isinstance(value, dict):
        raise CircuitcError(where, f"must be \"khepera\" or an object with {', '.join(GENE_ORDER)}")
    for gene in GENE_ORDER:
        if gene not in value:
            raise CircuitcError(f"{where}.{gene}", "missing")
    unknown = sorted(set(value) - set(GENE_ORDER))
    if unknown:
        raise CircuitcError(f"{where}.{unknown[0]}", f"unknown body parameter (known: {', '.join(GENE_ORDER)})")
    for gene in GENE_ORDER:
        v = value[gene]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise CircuitcError(f"{where}.{gene}", f"must be a number, got {json_type(v)}")
    plan = BodyPlan(**{g: float(value[g]) for g in GENE_ORDER})
    return check_body_plan(plan, where)


def json_type(value: object) -> str:
    """Name the JSON type of *value* for an error message."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    return "an object"
