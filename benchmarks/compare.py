"""The figures of issue 7 taken from the records benchmarks/run.py wrote (no runs here).

    python benchmarks/compare.py            # every case with a benchmarks/out/CASE_peers.json

For each case it prints

- the throughput table: particle-steps per second, wall seconds per simulated second and
  the mean time step each code chose, per code and resolution (1-thread runs, and the
  2-thread ones where they exist);
- the quotes: the fastest peer (the one with the highest particle-steps per second at the
  largest particle count every code ran at the same resolution, or at its finest run when
  no resolution is shared), the wall time W* at which it reaches its best error E*,
  mlsrk's error at W*, and for every peer the ratio of wall times at equal error
  (mlsrk's wall / the peer's wall at the error both curves reach).

A code's curve is the frontier of its runs (default options, 1 thread): the runs that no
other run of the same code beats in both wall time and error, by increasing wall. Values
between two runs are interpolated linearly in log-log; nothing is extrapolated: a level
below a curve's best run is "not reached", one above its cheapest run is reached "<=" that
run's wall (an upper bound).

Dam break: the error against Martin & Moyce grows with resolution for every code (the
converged fronts lead the experiment), so the quotes use a convergence metric instead,
error_consensus (see consensus_errors); both are printed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import OUT  # noqa: E402

SIM_SECONDS = {  # simulated seconds of each case (the dam break: T = 3 at a = 0.1 m)
    "dam_break_2d": 3.0 * math.sqrt(0.1 / (2 * 9.81)),
    "dam_break_3d": 3.0 * math.sqrt(0.1 / (2 * 9.81)),
    "taylor_green_2d": 1.0,
    "oscillating_plate_2d": 0.65,
}


def default_series(records, threads=1):
    """code -> its ok runs without options at `threads`, by resolution."""
    out = {}
    for r in records:
        if r.get("status") == "ok" and not r.get("options") and r.get("threads", 1) == threads:
            out.setdefault(r["code"], []).append(r)
    for rs in out.values():
        rs.sort(key=lambda r: r["resolution"])
    return out


def consensus_errors(records) -> None:
    """Dam break convergence metric, set on every ok record as error_consensus: the rms over
    the output times 0 < T ≤ 3 of Z − Z_c, where Z_c(T) is the pointwise median of the
    finest fronts of the *other* codes (default options, 1 thread). Leaving the code itself
    out keeps a code's own finest run from being its reference; the median keeps one
    outlying code from moving it. The reference codes are recorded in consensus_codes."""
    series = default_series(records)
    finest = {c: rs[-1] for c, rs in series.items()}
    for r in records:
        if r.get("status") != "ok" or "Z" not in r:
            continue
        others = [c for c in finest if c != r["code"]]
        if not others:
            continue
        T = np.asarray(r["T"])
        Zc = np.median([np.interp(T, finest[c]["T"], finest[c]["Z"]) for c in others], axis=0)
        sel = T > 0
        r["error_consensus"] = float(np.sqrt(np.mean((np.asarray(r["Z"])[sel] - Zc[sel]) ** 2)))
        r["consensus_codes"] = [f"{c} N={finest[c]['resolution']}" for c in sorted(others)]


def curve(rs, metric):
    """The error-against-wall frontier of a code's runs: the runs no other run of the same
    code beats in both wall time and error, by increasing wall (so decreasing error)."""
    pts = sorted((r["wall_seconds"], r[metric]) for r in rs if metric in r and r[metric] > 0)
    front = []
    for w, e in pts:
        if not front or e < front[-1][1]:
            front.append((w, e))
    return front


def _interp(x0, y0, x1, y1, x):
    s = (math.log(x) - math.log(x0)) / (math.log(x1) - math.log(x0))
    return math.exp(math.log(y0) + s * (math.log(y1) - math.log(y0)))


def wall_at_error(c, e):
    """(wall, bound) at which the frontier c first reaches error e: bound "=" (interpolated
    or a run), "<=" when even the cheapest run is below e, or None when no run reaches e."""
    if e >= c[0][1]:
        return c[0][0], "<=" if e > c[0][1] else "="
    for (w0, e0), (w1, e1) in zip(c, c[1:]):
        if e1 <= e <= e0:
            return (w1 if e == e1 else _interp(e0, w0, e1, w1, e)), "="
    return None, None


def error_at_wall(c, w):
    """(error, bound) of the frontier c at wall w: "=" interpolated, "<=" past the last run
    (its best error), None before the cheapest run."""
    if w < c[0][0]:
        return None, None
    if w >= c[-1][0]:
        return c[-1][1], "=" if w == c[-1][0] else "<="
    for (w0, e0), (w1, e1) in zip(c, c[1:]):
        if w0 <= w <= w1:
            return _interp(w0, e0, w1, e1, w), "="


def throughput_table(case, records) -> list[str]:
    t_sim = SIM_SECONDS[case]
    rows = ["| code | threads | N | particles | steps | mean dt (s) | wall s | M particle-steps/s | "
            "wall s per simulated s | load avg |", "|---|---|---|---|---|---|---|---|---|---|"]
    for threads in (1, 2):
        for code, rs in sorted(default_series(records, threads).items()):
            for r in rs:
                ps = r["particles"] * r["steps"] / r["wall_seconds"]
                dt = r.get("dt", float("nan")) / r.get("scale", 1.0) ** 0.5
                rows.append(f"| {code} | {threads} | {r['resolution']} | {r['particles']} | {r['steps']} | "
                            f"{dt:.2e} | {r['wall_seconds']:.2f} | {ps / 1e6:.3f} | "
                            f"{r['wall_seconds'] / t_sim:.1f} | {r['loadavg_start'][0]:.1f} |")
    return rows


def thread_table(records) -> list[str]:
    one, two = default_series(records, 1), default_series(records, 2)
    rows = ["| code | N | wall 1 thread (s) | wall 2 threads (s) | speed-up | load avg 1 / 2 |",
            "|---|---|---|---|---|---|"]
    for code in sorted(two):
        for r2 in two[code]:
            r1 = next((r for r in one.get(code, []) if r["resolution"] == r2["resolution"]), None)
            if r1:
                rows.append(f"| {code} | {r2['resolution']} | {r1['wall_seconds']:.2f} | {r2['wall_seconds']:.2f} | "
                            f"{r1['wall_seconds'] / r2['wall_seconds']:.2f} | "
                            f"{r1['loadavg_start'][0]:.1f} / {r2['loadavg_start'][0]:.1f} |")
    return rows if len(rows) > 2 else []


def fastest_peer(series):
    peers = {c: rs for c, rs in series.items() if c != "mlsrk"}
    if not peers:
        return None, None
    common = set.intersection(*[{r["resolution"] for r in rs} for rs in series.values()])
    def rate(r):
        return r["particles"] * r["steps"] / r["wall_seconds"]
    if common:
        n = max(common)
        best = max(peers, key=lambda c: rate(next(r for r in peers[c] if r["resolution"] == n)))
        return best, f"highest particle-steps/s at the shared resolution N = {n}"
    best = max(peers, key=lambda c: rate(peers[c][-1]))
    return best, "highest particle-steps/s at each code's finest run (no shared resolution)"


def quotes(case, records, metric) -> list[str]:
    series = default_series(records)
    if "mlsrk" not in series:
        return [f"no mlsrk runs for {case}"]
    fp, why = fastest_peer(series)
    if fp is None:
        return [f"no peer runs for {case}"]
    out = [f"metric: {metric}", f"fastest peer: {fp} ({why})"]
    m = curve(series["mlsrk"], metric)
    p = curve(series[fp], metric)
    w_best, e_best = p[-1]
    em, bound = error_at_wall(m, w_best)
    out.append(f"{fp} reaches its best error {e_best:.4g} at wall {w_best:.3g} s; mlsrk's error at that "
               f"wall: " + (f"{'' if bound == '=' else bound + ' '}{em:.4g}" if em is not None else
                            f"not reached: mlsrk's cheapest run takes {m[0][0]:.3g} s (error {m[0][1]:.4g})"))
    for code, rs in sorted(series.items()):
        if code == "mlsrk":
            continue
        p = curve(rs, metric)
        e = max(m[-1][1], p[-1][1])  # the smallest error both curves reach
        (wm, bm), (wp, bp) = wall_at_error(m, e), wall_at_error(p, e)
        fmt = lambda w, b: f"{'' if b == '=' else b + ' '}{w:.3g} s"  # noqa: E731
        line = f"vs {code}: at error {e:.4g} (the smallest both reach): mlsrk {fmt(wm, bm)}, {code} {fmt(wp, bp)}"
        if bm == "=" and bp == "=":
            line += f", wall ratio mlsrk/{code} = {wm / wp:.3g}"
        elif bm == "<=" and bp == "=":
            line += f", wall ratio mlsrk/{code} <= {wm / wp:.3g}"
        elif bm == "=" and bp == "<=":
            line += f", wall ratio mlsrk/{code} >= {wm / wp:.3g}"
        else:
            line += ", both reach it at their cheapest run: no ratio"
        out.append(line)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cases", nargs="*", default=None)
    ap.add_argument("--out", default=OUT)
    args = ap.parse_args(argv)
    cases = args.cases or [c for c in SIM_SECONDS if os.path.exists(os.path.join(args.out, f"{c}_peers.json"))]
    for case in cases:
        with open(os.path.join(args.out, f"{case}_peers.json")) as f:
            records = json.load(f)["records"]
        print(f"## {case}\n")
        print("\n".join(throughput_table(case, records)) + "\n")
        tt = thread_table(records)
        if tt:
            print("\n".join(tt) + "\n")
        if case.startswith("dam_break"):
            consensus_errors(records)
            for line in quotes(case, records, "error"):
                print("  " + line)
            print()
            for line in quotes(case, records, "error_consensus"):
                print("  " + line)
        else:
            for line in quotes(case, records, "error"):
                print("  " + line)
        if case.startswith("taylor_green"):
            print("\n| code | N | L1 (the error) | L∞ | max speed / exact | PySPH's own L1 of the speed |"
                  "\n|---|---|---|---|---|---|")
            for code, rs in sorted(default_series(records).items()):
                for r in rs:
                    ms = r.get("max_speed_ratio", r.get("max_speed_ratio_t_end", float("nan")))
                    own = f"{r['pysph_l1']:.4f}" if "pysph_l1" in r else ""
                    print(f"| {code} | {r['resolution']} | {r['error']:.4f} | {r['linf_error']:.4f} | {ms:.3f} | {own} |")
        if case.startswith("oscillating_plate"):
            print("\n| code | n | period s | vs thin plate 0.2541 | vs SPH 0.284 | vs plane-strain FE 0.2550 | peak tip y (m) |"
                  "\n|---|---|---|---|---|---|---|")
            for code, rs in sorted(default_series(records).items()):
                for r in rs:
                    print(f"| {code} | {r['resolution']} | {r['period']:.4f} | {r['period'] / r['period_thin_plate'] - 1:+.2%} | "
                          f"{r['error_vs_sph']:+.2%} | {r['error_vs_fe']:+.2%} | {max(r['peak_amplitudes']):.4f} |")
        print()


if __name__ == "__main__":
    main()
