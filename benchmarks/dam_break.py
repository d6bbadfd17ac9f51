"""Dam break (n² = 2) against Martin & Moyce (1952): front error against wall time over
resolutions, 2D and 3D. Writes benchmarks/out/dam_break.json and dam_break.png.

    python benchmarks/dam_break.py            # 2D cells 10..40, 3D cells 5..12
    python benchmarks/dam_break.py --quick
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from _common import OUT, commit, write_json  # noqa: E402
from mlsrk.validation import dam_break  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    runs = [(2, c) for c in ([10, 20] if args.quick else [10, 20, 40, 60])]
    runs += [(3, c) for c in ([5] if args.quick else [5, 8, 12])]
    records, rev = [], commit()
    print(f"{'dim':>3} {'cells':>5} {'particles':>9} {'steps':>6} {'wall s':>8} {'rms':>6} {'max':>6}")
    for dim, cells in runs:
        r = dam_break(dim, cells, threads=args.threads)
        r.update(code="mlsrk", method="MLSRK", commit=rev)
        records.append(r)
        print(f"{dim:>3} {cells:>5} {r['particles']:>9} {r['steps']:>6} {r['wall_seconds']:>8.2f} "
              f"{r['error']:>6.3f} {r['max_error']:>6.3f}", flush=True)
    path = write_json("dam_break.json", records)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for dim in (2, 3):
        rs = [r for r in records if r["dim"] == dim]
        ax1.loglog([r["wall_seconds"] for r in rs], [r["error"] for r in rs], "o-", label=f"mlsrk {dim}D")
        for r in rs:
            ax2.plot(r["T"], r["Z"], lw=1, label=f"{dim}D, {r['cells']} cells")
    ax2.plot(rs[0]["T_ref"], rs[0]["Z_ref"], "ks", label="Martin & Moyce 1952")
    ax1.set_xlabel("wall time (s)"); ax1.set_ylabel("rms front error (Z)"); ax1.legend(); ax1.grid(True, which="both", alpha=.3)
    ax2.set_xlabel("T = t sqrt(2g/a)"); ax2.set_ylabel("Z = z/a"); ax2.legend(fontsize=7); ax2.grid(alpha=.3)
    fig.suptitle(f"Dam break, n²=2 (commit {rev})")
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "dam_break.png"), dpi=110)
    print("wrote", path)


if __name__ == "__main__":
    main()
