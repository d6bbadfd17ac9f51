"""Solver parameters: the core's table (cpp/include/mlsrk/time_stepping/solver_params.hpp,
name, default, range, unit, doc), read here for mlsrk.Simulation's keyword arguments, the
scene files' [solver] keys, results-file attributes (Simulation.describe) and the reference
in the docs (`reference()`). Adding a parameter is one row in C++."""

from __future__ import annotations

import math

from . import _core, _validate

__all__ = ["SOLVER_PARAMETERS", "solver_params", "describe", "reference"]

#: name -> {kind ("real", "int", "bool", "choice"), default, lo, hi, lo_open, hi_open,
#: range (as errors quote it), unit, doc, note, choices}, in the table's order.
SOLVER_PARAMETERS: dict = {row["name"]: row for row in _core.solver_parameters()}


def check_value(name: str, value):
    """`value` of parameter `name` with the right type (numbers as strings or booleans are
    refused, whole numbers never truncated) and in its range (the core's rule)."""
    row = SOLVER_PARAMETERS[name]
    kind = row["kind"]
    if kind == "bool":
        return _validate.boolean(name, value)
    if kind == "choice":
        return _validate.choice(name, value, tuple(row["choices"]))
    v = _validate.integer(name, value) if kind == "int" else \
        _validate.number(name, value, row["range"])
    if not _core.solver_param_in_range(name, v):
        note = f" ({row['note']})" if row["note"] else ""
        raise ValueError(f"{name} must be {row['range']}, got {value!r}{note}")
    return v


def solver_params(values: dict) -> "_core.SolverParams":
    """Core parameters from `values` (name -> value; the others keep their defaults),
    every value checked: ValueError naming the parameter, the value and its range."""
    p = _core.SolverParams()
    for name, value in values.items():
        if name not in SOLVER_PARAMETERS:
            raise ValueError(f"unknown solver parameter {name!r}; known: "
                             f"{', '.join(SOLVER_PARAMETERS)}")
        setattr(p, name, check_value(name, value))
    return p


def describe(p: "_core.SolverParams") -> dict:
    """Every parameter's value (for results files: how a run was made)."""
    return {name: getattr(p, name) for name in SOLVER_PARAMETERS}


def _default_text(row) -> str:
    d = row["default"]
    if row["kind"] == "bool":
        return "true" if d else "false"
    if row["kind"] == "choice":
        return f'"{d}"'
    return f"{d:g}" if isinstance(d, float) and math.isfinite(d) else str(d)


def reference() -> str:
    """A Markdown table of the parameters (docs/parameters.md is this text)."""
    lines = ["| parameter | default | allowed | unit | meaning |", "|---|---|---|---|---|"]
    for name, row in SOLVER_PARAMETERS.items():
        doc = row["doc"] + (f" ({row['note']})" if row["note"] else "")
        lines.append(f"| `{name}` | {_default_text(row)} | {row['range']} | {row['unit']} | "
                     f"{doc} |")
    return "\n".join(lines) + "\n"
