"""mlsrk itself, driven like the peers: the case from mlsrk.validation, one record.

    python benchmarks/peers/mlsrk_self.py --case dam_break_2d --resolution 20 --threads 1 \
        --option kernel_scale=1.3 --option cfl=0.6

Options are Simulation keyword arguments (kernel_scale, regularization, blending, cfl, ...).
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _case import CASES, emit, missing, parse_args, set_thread_env  # noqa: E402


def main(argv=None):
    args = parse_args(__doc__, argv)
    set_thread_env(args.threads)
    import mlsrk
    from mlsrk import validation
    if args.case == "dam_break_2d":
        case = CASES[args.case]
        r = validation.dam_break(2, args.resolution, a=case.a, threads=args.threads, **args.options)
        rec = case.error(r["T"], r["Z"])  # same measure as the peers (identical to r["error"])
        rec.update({k: r[k] for k in ("particles", "steps", "threads", "wall_seconds", "timings")})
        rec["dt"] = case.t_end_T * case.t_scale() / r["steps"]
    elif args.case == "taylor_green_2d":
        if not hasattr(validation, "taylor_green"):
            missing("mlsrk.validation.taylor_green is not in this checkout")
        r = validation.taylor_green(args.resolution, threads=args.threads, **args.options)
        rec = dict(r)
        rec["dt"] = r.get("dt", r.get("t_end", 1.0) / max(r["steps"], 1))
    else:
        missing(f"mlsrk has no case {args.case}")
    rec.update({"case": args.case, "code": "mlsrk", "method": "MLSRK", "dim": 2,
                "resolution": args.resolution, "options": args.options,
                "wall_scope": "Simulation.advance calls only (+ reading positions at output "
                              "times); excludes construction, particle seeding, hydrostatic init",
                "version": getattr(mlsrk, "__version__", "unknown")})
    emit(rec)


if __name__ == "__main__":
    main()
