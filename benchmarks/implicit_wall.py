"""Wall time at equal dam-break error, interleaved (issue 16): mlsrk implicit and explicit
against SPlisHSPlasH DFSPH, each run in its own process (benchmarks/peers/ drivers), the
configurations taken in turn for `--rounds` rounds so that a shared machine's load falls on
all of them alike; the fastest wall of each is kept (steps and front are the same bits every
round). The error is the distance to the consensus front of the peers' finest runs
(implicit_steps.py, benchmarks/out/dam_break_{2,3}d_peers.json). Writes
benchmarks/out/implicit_wall_{2,3}d.json.

    python benchmarks/implicit_wall.py                      # 2D, 3 rounds
    python benchmarks/implicit_wall.py --dim 3 --rounds 2
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _common import commit, run_peer, write_json  # noqa: E402
from implicit_steps import consensus_error, peer_fronts  # noqa: E402


# (label, driver, resolution, method, options)
CONFIGS = {
    2: [("dfsph", "splishsplash.py", 40, "dfsph", {}),
        ("dfsph", "splishsplash.py", 20, "dfsph", {}),
        ("explicit", "mlsrk_self.py", 10, None, {}),
        ("explicit", "mlsrk_self.py", 20, None, {}),
        ("implicit", "mlsrk_self.py", 20, None, {"time_integration": "implicit"}),
        ("implicit cfl 0.2", "mlsrk_self.py", 20, None, {"time_integration": "implicit", "cfl": 0.2}),
        ("implicit cfl 0.2", "mlsrk_self.py", 10, None, {"time_integration": "implicit", "cfl": 0.2})],
    # 3D DFSPH since its scene keeps the fluid 3r from the mesh walls (peers/splishsplash.py)
    3: [("dfsph", "splishsplash.py", 14, "dfsph", {}),
        ("dfsph", "splishsplash.py", 10, "dfsph", {}),
        ("explicit", "mlsrk_self.py", 8, None, {}),
        ("explicit", "mlsrk_self.py", 10, None, {}),
        ("implicit", "mlsrk_self.py", 6, None, {"time_integration": "implicit"}),
        ("implicit", "mlsrk_self.py", 8, None, {"time_integration": "implicit"}),
        ("implicit", "mlsrk_self.py", 10, None, {"time_integration": "implicit"}),
        ("implicit cfl 0.6", "mlsrk_self.py", 8, None, {"time_integration": "implicit", "cfl": 0.6}),
        ("implicit cfl 0.6", "mlsrk_self.py", 10, None, {"time_integration": "implicit", "cfl": 0.6}),
        ("implicit cfl 0.2", "mlsrk_self.py", 8, None, {"time_integration": "implicit", "cfl": 0.2}),
        ("implicit cfl 0.2", "mlsrk_self.py", 10, None, {"time_integration": "implicit", "cfl": 0.2})],
}


def run_one(dim, driver, n, method, options, threads, timeout):
    return run_peer(f"dam_break_{dim}d", driver, n, method=method, options=options,
                    threads=threads, timeout=timeout)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=900.0)
    args = ap.parse_args(argv)
    finest, _ = peer_fronts(args.dim)
    best = {}
    for k in range(args.rounds):
        for label, driver, n, method, options in CONFIGS[args.dim]:
            rec = run_one(args.dim, driver, n, method, options, args.threads, args.timeout)
            key = (label, n)
            walls = best.get(key, {}).get("walls", []) + [rec["wall_seconds"]]
            rec.update(label=label, resolution=n, walls=walls, wall_seconds=min(walls),
                       # a peer's own finest run is left out of the consensus it is measured against
                       error_consensus=consensus_error(rec, {c: f for c, f in finest.items()
                                                             if not (method and c == f"splishsplash_{method}")}),
                       commit=commit(), status="ok")
            best[key] = rec
            print(f"round {k + 1}: {label:>17} {n:>3} cells  steps {rec['steps']:>5}  wall {walls[-1]:7.2f} s  "
                  f"err {rec['error_consensus']:.3f}  loadavg {rec.get('loadavg_end', [0])[0]:.1f}", flush=True)
    print(f"\n{'':>17} {'cells':>5} {'steps':>6} {'best wall s':>11} {'err cons':>8}")
    for (label, n), rec in best.items():
        print(f"{label:>17} {n:>5} {rec['steps']:>6} {rec['wall_seconds']:>11.2f} {rec['error_consensus']:>8.3f}")
    print("wrote", write_json(f"implicit_wall_{args.dim}d.json", list(best.values())))


if __name__ == "__main__":
    main()
