"""Independent checks: degrees of freedom, constraint classification, virtual work."""

from __future__ import annotations

import re

import numpy as np
from tests.unit._gen_helpers import (
    assert_close,
    check_mcq_key,
    correct_text,
    mcq_variants,
    numeric_variants,
)

G = 9.81


def _dof(p: dict) -> int:
    n, r, k = int(p["N"]), int(p["R"]), int(p["k"])
    # count coordinates one body at a time, then remove one per constraint
    coords = {"space": [3] * n, "plane": [2] * n, "rigid": [6] * r + [3] * n}[p["scenario"]]
    return sum(coords) - k


def test_degrees_of_freedom_count() -> None:
    for p, key, _ in numeric_variants("constraints.degrees-of-freedom", 80):
        assert key == _dof(p) and key >= 1
    for p, item in mcq_variants("constraints.degrees-of-freedom", 40):
        assert correct_text(item) == f"${_dof(p)}$"
        values = [int(o.text.strip("$")) for o in item.options]
        assert len(set(values)) == len(values) and min(values) >= 1


def _classify(constraint_tex: str) -> str:
    """Read the displayed constraint: inequalities and differential relations are
    non-holonomic; an explicit ``t`` makes it rheonomous."""
    holonomic = r"\ge" not in constraint_tex and not re.search(r"\bd[xy]\b|d\\phi", constraint_tex)
    rheonomous = re.search(r"(?<![A-Za-z\\])t(?![A-Za-z])", constraint_tex) is not None
    return (("Holonomic" if holonomic else "Non-holonomic") + " and "
            + ("rheonomous" if rheonomous else "scleronomous"))


def test_constraint_classification_independent_reading() -> None:
    seen = set()
    for _, item in mcq_variants("constraints.classification", 80):
        tex = re.search(r"\$\$(.*)\$\$", item.stem)
        assert tex, item.stem
        expected = _classify(tex.group(1))
        assert correct_text(item) == expected, (tex.group(1), correct_text(item))
        seen.add(expected)
    assert len(seen) == 4  # every class occurs


def test_lever_torque_balance() -> None:
    for p, key, _ in numeric_variants("virtual-work.lever"):
        # moments about the fulcrum (SI): F b = m g a
        assert_close(key * p["b"] / 100, p["m"] * G * p["a"] / 100)
    check_mcq_key("virtual-work.lever", lambda p: p["m"] * G * p["a"] / p["b"])


def test_pulley_virtual_displacements() -> None:
    rng = np.random.default_rng(1)
    for p, key, _ in numeric_variants("virtual-work.pulley"):
        ds = float(rng.uniform(0.01, 0.1))  # pull the free end by ds; the load rises ds/n
        work = key * ds - p["m"] * G * ds / p["n"]
        assert abs(work) <= 1e-9 * key * ds
    check_mcq_key("virtual-work.pulley", lambda p: p["m"] * G / p["n"])


def test_degrees_of_freedom_feedback_quotes_the_rule_of_the_system() -> None:
    """2N − k in a plane, 6 per free rigid body: no option feedback quotes 3N − k there."""
    rule = {"space": "3N − k", "plane": "2N − k", "rigid": "6R + 3N − k"}
    seen = set()
    for p, item in mcq_variants("constraints.degrees-of-freedom", 120):
        seen.add(p["scenario"])
        for o in item.options:
            if o.correct or o.misconception == "near-miss":
                continue
            assert rule[p["scenario"]] in o.feedback, (p["scenario"], o.misconception, o.feedback)
            if p["scenario"] != "space":
                assert "n = 3N − k" not in o.feedback, (p["scenario"], o.feedback)
            if p["scenario"] == "rigid" and o.misconception == "rigid-body-3-dof":
                assert "6 degrees of freedom" in o.feedback
        assert re.fullmatch(r"Correct: \$n = \d+\$\.", item.options[item.correct_index()].feedback)
    assert seen == set(rule)
