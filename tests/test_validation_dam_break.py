"""Quick dam break (n² = 2) against Martin & Moyce (1952). The full sweep is
benchmarks/dam_break.py. Tolerance: simulated surge fronts run ahead of the experiment
(whose gate took time to lift) by up to ~0.3a at T ≈ 2–3 in the literature and here, so
the rms front error over 0 < T ≤ 3 must stay below 0.35 (in units of the column width a);
a broken solver (no flow, or an explosion) is off by more than 1."""

import numpy as np
import pytest

from mlsrk.validation import dam_break


@pytest.mark.parametrize("dim,cells", [(2, 10), (3, 5)])
def test_dam_break_front_follows_martin_moyce(dim, cells):
    r = dam_break(dim, cells)
    Z = np.array(r["Z"])
    print(f"dim={dim} cells={cells} particles={r['particles']} steps={r['steps']} "
          f"rms={r['error']:.3f} max={r['max_error']:.3f} wall={r['wall_seconds']:.1f}s")
    assert r["error"] < 0.35
    assert np.all(np.diff(Z) > -0.05), "the front must not move back"
    assert 3.0 < Z[-1] < 4.5


def test_a_run_shorter_than_the_first_reference_point_reports_nan():
    # Martin & Moyce's first point is at T ≈ 0.4: a throughput run to T = 0.1 has no error
    # to report (it raised a bare numpy ValueError), but its front and counts are there.
    r = dam_break(2, 6, t_end=0.1)
    assert np.isnan(r["error"]) and np.isnan(r["max_error"])
    assert r["T_ref"] == [] and r["steps"] > 0 and len(r["Z"]) == 3
    assert r["error_metric"].endswith("T<=0.1")


@pytest.mark.parametrize("kwargs,words", [
    ({"t_end": -1.0}, "t_end"), ({"t_end": float("nan")}, "t_end"), ({"cells": 0}, "cells"),
    ({"cells": 1.5}, "cells"), ({"dim": 4}, "dim"), ({"a": 0.0}, "a"),
    ({"sound_speed_factor": -2.0}, "sound_speed_factor")])
def test_bad_arguments_name_the_parameter(kwargs, words):
    args = {"dim": 2, "cells": 6, **kwargs}
    with pytest.raises(ValueError, match=words):
        dam_break(args.pop("dim"), args.pop("cells"), **args)
