"""Accuracy against run time, mlsrk side by side with peer codes (issue 7).

Runs CASE for each code at each resolution, each run in its own process
(benchmarks/peers/DRIVER.py), and collects one JSON record per run in
benchmarks/out/CASE_peers.json (merged with the records already there, a rerun of the
same code/resolution/options replaces the old record) and the plot of error against wall
time (log-log, one curve per code/method) in benchmarks/out/CASE_peers.png.

    python benchmarks/run.py dam_break_2d
    python benchmarks/run.py dam_break_2d --codes mlsrk,taichi_mpm --resolutions 10,20,40
    python benchmarks/run.py dam_break_2d --codes mlsrk --mlsrk-options "kernel_scale=1.0,1.5;cfl=0.4,0.8"
    python benchmarks/run.py dam_break_2d --plot-only

A peer that is not installed is skipped with a message; a run that fails or times out is
recorded with its failure (status, stderr tail) and left out of the plot, never faked.
Wall seconds are each code's simulation loop only (see each record's wall_scope).
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import OUT, commit, machine  # noqa: E402

PEERS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "peers")

# code name -> (driver, method passed to it, default resolutions per case)
CODES = {
    "mlsrk": ("mlsrk_self.py", None, {"dam_break_2d": [10, 20, 40], "taylor_green_2d": [16, 32, 48],
                                      "oscillating_plate_2d": [3, 5, 7], "dam_break_3d": [6, 10, 14]}),
    "taichi_mpm": ("taichi_mpm.py", None, {"dam_break_2d": [10, 20, 40, 80], "dam_break_3d": [6, 10, 14, 20]}),
    "splishsplash_wcsph": ("splishsplash.py", "wcsph", {"dam_break_2d": [10, 20, 40], "dam_break_3d": [6, 10, 14]}),
    "splishsplash_dfsph": ("splishsplash.py", "dfsph", {"dam_break_2d": [10, 20, 40], "dam_break_3d": [6, 10, 14]}),
    "pysph_wcsph": ("pysph_sph.py", "wcsph", {"dam_break_2d": [10, 20, 40]}),
    "pysph_edac": ("pysph_sph.py", "edac", {"taylor_green_2d": [20, 35, 50]}),
    "pysph_tvf": ("pysph_sph.py", "tvf", {"taylor_green_2d": [20, 35]}),
    "pysph_solid": ("pysph_sph.py", "solid", {"oscillating_plate_2d": [3, 5, 7]}),
}
DEFAULT_CODES = {"dam_break_2d": "mlsrk,taichi_mpm,splishsplash_wcsph,splishsplash_dfsph,pysph_wcsph",
                 "taylor_green_2d": "mlsrk,pysph_edac,pysph_tvf",
                 "oscillating_plate_2d": "mlsrk,pysph_solid",
                 "dam_break_3d": "mlsrk,taichi_mpm,splishsplash_dfsph"}
CASE_NAMES = list(DEFAULT_CODES)
MISSING = 3


def option_grid(spec: str | None) -> list[dict]:
    """"kernel_scale=1.0,1.5;cfl=0.4,0.8" -> the 4 combinations."""
    if not spec:
        return [{}]
    keys, values = [], []
    for part in spec.split(";"):
        k, v = part.split("=", 1)
        keys.append(k.strip())
        values.append([json.loads(x) for x in v.split(",")])
    return [dict(zip(keys, combo)) for combo in itertools.product(*values)]


def series_label(r: dict) -> str:
    lab = r["code"]
    opts = r.get("options") or {}
    if opts:
        lab += " " + " ".join(f"{k}={v}" for k, v in sorted(opts.items()))
    if r.get("threads", 1) != 1:
        lab += f" threads={r['threads']}"
    return lab


def run_one(case, code, res, threads, options, timeout) -> dict | None:
    driver, method, _ = CODES[code]
    cmd = [sys.executable, os.path.join(PEERS, driver), "--case", case, "--resolution", str(res),
           "--threads", str(threads)]
    if method:
        cmd += ["--method", method]
    for k, v in options.items():
        cmd += ["--option", f"{k}={json.dumps(v)}"]
    base = {"case": case, "code": code, "resolution": res, "threads": threads, "options": options,
            "command": " ".join(cmd[1:]), "loadavg_start": list(os.getloadavg()),
            "started": time.strftime("%Y-%m-%dT%H:%M:%S")}
    t0 = time.perf_counter()
    # own session, so a timeout ends the driver and anything it started
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
        p = subprocess.CompletedProcess(cmd, proc.returncode, out, err)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        base.update(status="timeout", process_seconds=time.perf_counter() - t0)
        print(f"  {code} N={res}: timed out after {timeout} s", flush=True)
        return base
    base["process_seconds"] = time.perf_counter() - t0
    if p.returncode == MISSING:
        msg = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "not installed"
        print(f"  skipping {code}: {msg}", flush=True)
        return None
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("RECORD ")]
    if p.returncode != 0 or not lines:
        base.update(status="failed", returncode=p.returncode,
                    stderr_tail=(p.stderr or p.stdout)[-1500:])
        print(f"  {code} N={res}: FAILED (exit {p.returncode}): "
              f"{(p.stderr or p.stdout).strip().splitlines()[-1:] }", flush=True)
        return base
    rec = json.loads(lines[-1][7:])
    base.update(rec)
    base["options"] = options
    import math
    base["status"] = "ok" if math.isfinite(rec.get("error", float("nan"))) else "diverged"
    if case.startswith("dam_break") and base["status"] == "ok" and max(rec["Z"]) > 0.98 * 5.0:
        # the 'front' reached the far wall (5a) by T = 3, where every sane run is near 4a:
        # particles were thrown out of the flow, so max x no longer measures a front
        base["status"] = "particles_escaped"
    return base


def key(r):
    return (r["code"], r["resolution"], json.dumps(r.get("options") or {}, sort_keys=True), r["threads"])


def plot(case: str, records: list, path: str, rev: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [r for r in records if r.get("status") == "ok"]
    series = {}
    for r in ok:
        series.setdefault(series_label(r), []).append(r)
    consensus = case.startswith("dam_break") and any("error_consensus" in r for r in ok)
    if consensus:
        fig, (ax1, ax3, ax2) = plt.subplots(1, 3, figsize=(17, 4.8))
    else:
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.6))
    markers = itertools.cycle("os^Dv<>p*h")
    for lab, rs in sorted(series.items()):
        rs.sort(key=lambda r: r["resolution"])
        m = next(markers)
        line, = ax1.loglog([r["wall_seconds"] for r in rs], [r["error"] for r in rs], m + "-", label=lab)
        for r in rs:
            ax1.annotate(str(r["resolution"]), (r["wall_seconds"], r["error"]), fontsize=7,
                         textcoords="offset points", xytext=(3, 3))
        if consensus:
            rc = [r for r in rs if "error_consensus" in r]
            ax3.loglog([r["wall_seconds"] for r in rc], [r["error_consensus"] for r in rc], m + "-",
                       color=line.get_color(), label=lab)
            for r in rc:
                ax3.annotate(str(r["resolution"]), (r["wall_seconds"], r["error_consensus"]), fontsize=7,
                             textcoords="offset points", xytext=(3, 3))
        if "T" in rs[-1] and case.startswith("dam_break"):
            ax2.plot(rs[-1]["T"], rs[-1]["Z"], lw=1, color=line.get_color(),
                     label=f"{lab}, N={rs[-1]['resolution']}")
        elif "tip_y" in rs[-1]:
            ax2.plot(rs[-1]["t"], rs[-1]["tip_y"], lw=1, color=line.get_color(),
                     label=f"{lab}, n={rs[-1]['resolution']}, T={rs[-1]['period']:.4f} s")
        elif not case.startswith("dam_break"):
            ax2.loglog([r["particles"] for r in rs], [r["error"] for r in rs], m + "-",
                       color=line.get_color(), label=lab)
    ax1.set_xlabel("wall time, simulation loop (s)")
    ax1.set_ylabel(ok[0]["error_metric"] if ok else "error")
    ax1.grid(True, which="both", alpha=.3)
    ax1.legend(fontsize=7)
    ax1.set_title("error against wall time (labels: resolution N)", fontsize=9)
    if consensus:
        ax3.set_xlabel("wall time, simulation loop (s)")
        ax3.set_ylabel("rms(Z - Z_consensus), 0<T<=3")
        ax3.grid(True, which="both", alpha=.3)
        ax3.legend(fontsize=7)
        ax3.set_title("distance to the median finest front of the other codes", fontsize=9)
    if case.startswith("dam_break") and ok:
        ax2.plot(ok[0]["T_ref"], ok[0]["Z_ref"], "ks", ms=4, label="Martin & Moyce 1952")
        ax2.set_xlabel("T = t sqrt(2g/a)")
        ax2.set_ylabel("Z = (max x + dx/2)/a")
        ax2.legend(fontsize=7)
        ax2.grid(alpha=.3)
        ax2.set_title("front, finest run of each code", fontsize=9)
    elif case.startswith("oscillating_plate") and ok:
        ax2.set_xlabel("t (s)")
        ax2.set_ylabel("tip displacement y (m)")
        ax2.legend(fontsize=7)
        ax2.grid(alpha=.3)
        ax2.set_title("tip, finest run of each code", fontsize=9)
    elif ok:
        ax2.set_xlabel("particles")
        ax2.set_ylabel(ok[0]["error_metric"])
        ax2.legend(fontsize=7)
        ax2.grid(True, which="both", alpha=.3)
        ax2.set_title("error against particle count", fontsize=9)
    threads = sorted({r["threads"] for r in ok})
    fig.suptitle(f"{case}: threads {threads}, commit {rev}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


EXTRA = {  # case -> (column header, value of a record)
    "dam_break": ("Z(T=3) / consensus error",
                  lambda r: (f"{r['Z'][-1]:.2f}" if "Z" in r else "") +
                  (f" / {r['error_consensus']:.3f}" if "error_consensus" in r else "")),
    "taylor_green": ("L∞", lambda r: f"{r['linf_error']:.3f}" if "linf_error" in r else ""),
    "oscillating_plate": ("period s", lambda r: f"{r['period']:.4f}" if "period" in r else ""),
}


def extra_column(case: str):
    for k, v in EXTRA.items():
        if case.startswith(k):
            return v
    return ("", lambda r: "")


def table(records: list) -> str:
    """One markdown table per code/method (series), rows by resolution."""
    series = {}
    for r in records:
        series.setdefault(series_label(r), []).append(r)
    out = []
    for lab in sorted(series):
        rs = sorted(series[lab], key=lambda r: r["resolution"])
        head, val = extra_column(rs[0]["case"])
        out += [f"**{lab}** ({rs[0].get('method', '')}, {rs[0].get('version', '')})", "",
                f"| N | particles | steps | mean dt (s) | wall s | µs/particle-step | error | {head} | load avg | status |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        for r in rs:
            la = r.get("loadavg_start", [float("nan")])[0]
            if r.get("status") in ("ok", "diverged", "particles_escaped"):
                us = 1e6 * r["wall_seconds"] / (r["particles"] * r["steps"])
                dt = r.get("dt", float("nan")) / r.get("scale", 1.0) ** 0.5  # in the case's units
                out.append(f"| {r['resolution']} | {r['particles']} | {r['steps']} | {dt:.2e} | "
                           f"{r['wall_seconds']:.2f} | {us:.2f} | {r['error']:.3f} | {val(r)} | {la:.1f} | {r['status']} |")
            else:
                out.append(f"| {r['resolution']} | | | | | | | | {la:.1f} | {r.get('status')} |")
        out.append("")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", choices=CASE_NAMES)
    ap.add_argument("--codes", default=None, help="comma list; default: every code with this case")
    ap.add_argument("--resolutions", default=None,
                    help="comma list of N for every code; default: each code's own list")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--mlsrk-options", default=None,
                    help='sweep of Simulation options, e.g. "kernel_scale=1.0,1.5;cfl=0.4,0.8"')
    ap.add_argument("--peer-option", action="append", default=[], metavar="CODE:KEY=VALUE",
                    help="option passed to one code's driver (e.g. splishsplash_wcsph:cfl=0.2), repeatable")
    ap.add_argument("--timeout", type=float, default=240.0, help="seconds per run")
    ap.add_argument("--out", default=OUT, help="folder for the JSON and the plot (default benchmarks/out)")
    ap.add_argument("--fresh", action="store_true", help="drop the records already in the JSON")
    ap.add_argument("--plot-only", action="store_true")
    args = ap.parse_args(argv)

    os.makedirs(args.out, exist_ok=True)
    jpath = os.path.join(args.out, f"{args.case}_peers.json")
    ppath = os.path.join(args.out, f"{args.case}_peers.png")
    old = []
    if os.path.exists(jpath) and not args.fresh:
        with open(jpath) as f:
            old = json.load(f)["records"]
    rev = commit()
    new = []
    if not args.plot_only:
        codes = (args.codes or DEFAULT_CODES[args.case]).split(",")
        for code in codes:
            if code not in CODES:
                sys.exit(f"unknown code {code!r}; known: {', '.join(CODES)}")
            default_res = CODES[code][2].get(args.case)
            if default_res is None:
                print(f"skipping {code}: no driver for case {args.case}")
                continue
            resolutions = [int(x) for x in args.resolutions.split(",")] if args.resolutions else default_res
            grids = option_grid(args.mlsrk_options) if code == "mlsrk" else [{}]
            fixed = {}
            for po in args.peer_option:
                c, kv = po.split(":", 1)
                if c == code:
                    k, v = kv.split("=", 1)
                    fixed[k] = json.loads(v)
            grids = [dict(g, **fixed) for g in grids]
            print(f"{code}:", flush=True)
            skipped = False
            for opts in grids:
                for res in resolutions:
                    r = run_one(args.case, code, res, args.threads, opts, args.timeout)
                    if r is None:
                        skipped = True
                        break
                    r["commit"] = rev
                    new.append(r)
                    if r.get("status") in ("ok", "diverged", "particles_escaped"):
                        print(f"  {series_label(r)} N={res}: {r['particles']} particles, {r['steps']} steps, "
                              f"wall {r['wall_seconds']:.2f} s, error {r['error']:.4f} [{r['status']}], "
                              f"load {r['loadavg_start'][0]:.1f}", flush=True)
                if skipped:
                    break
    keys = {key(r) for r in new}
    records = [r for r in old if key(r) not in keys] + new
    with open(jpath, "w") as f:
        json.dump({"case": args.case, "machine": machine(), "records": records}, f, indent=1)
    if args.case.startswith("dam_break"):
        from compare import consensus_errors
        # derived, after the JSON is written: recomputed from the stored fronts every time
        consensus_errors(records)
    plot(args.case, records, ppath, rev)
    print(table(records))
    print("wrote", jpath, "and", ppath)


if __name__ == "__main__":
    main()
