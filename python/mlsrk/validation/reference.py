"""Reference data shipped with mlsrk (copied from the literature; see each CSV's header)."""

from __future__ import annotations

from importlib import resources

import numpy as np


def load_csv(name: str) -> dict:
    text = resources.files(__package__).joinpath("data", name).read_text()
    rows = [ln for ln in text.splitlines() if ln and not ln.startswith("#")]
    header = rows[0].split(",")
    data = np.array([[float(v) for v in r.split(",")] for r in rows[1:]])
    return {h: data[:, k] for k, h in enumerate(header)}


def martin_moyce() -> tuple[np.ndarray, np.ndarray]:
    """Dam-break surge front Z = z/a against T = t√(2g/a) for n² = 2 (Martin & Moyce 1952)."""
    d = load_csv("martin_moyce_1952.csv")
    return d["T"], d["Z"]
