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
        case = CASES[args.case]
        r = validation.taylor_green(args.resolution, t_end=case.t_end, re=case.re, threads=args.threads,
                                    **args.options)
        # error: mlsrk's own L1 at t_end = 1 (the formula of _case.TaylorGreen2D.error)
        rec = {k: r[k] for k in ("particles", "steps", "threads", "wall_seconds", "timings", "error",
                                 "linf_error", "error_metric", "max_speed_ratio_t_end",
                                 "kinetic_energy_ratio_t_end", "decay_rate", "decay_rate_exact",
                                 "diverged", "settings")}
        rec["error_metric"] = "L1 |u - u_exact| / max|u_exact| at t=1 (Re=100)"
        rec["t_end"] = case.t_end
        rec["dt"] = case.t_end / max(r["steps"], 1)
        rec["wall_scope"] = ("stable_dt + step loop, + sampling errors and energies every 0.1 s; "
                             "excludes construction, seeding and the initial pressure")
    elif args.case == "oscillating_plate_2d":
        case = CASES[args.case]
        r = validation.oscillating_plate(args.resolution, v_f=case.v_f, t_end=case.t_end,
                                         sample_interval=case.sample_interval, threads=args.threads,
                                         **args.options)
        rec = case.error(r["t"], r["tip_y"])  # same measure as the peers (identical to r["period"])
        rec.update({k: r[k] for k in ("particles", "steps", "threads", "wall_seconds", "timings",
                                      "energy_ratio", "settings")})
        rec["period_mlsrk_validation"] = r["period"]
        rec["wall_scope"] = ("Simulation.advance calls + reading the tip and det F every 2 ms; "
                             "excludes construction and seeding")
        rec["t_end"] = case.t_end
        rec["dt"] = case.t_end / max(r["steps"], 1)
    elif args.case == "dam_break_3d":
        case = CASES[args.case]
        r = validation.dam_break(3, args.resolution, a=case.a, threads=args.threads, **args.options)
        rec = case.error(r["T"], r["Z"])
        rec.update({k: r[k] for k in ("particles", "steps", "threads", "wall_seconds", "timings")})
        rec["dt"] = case.t_end_T * case.t_scale() / r["steps"]
    else:
        missing(f"mlsrk has no case {args.case}")
    rec.update({"case": args.case, "code": "mlsrk", "method": "MLSRK", "dim": 3 if args.case.endswith("3d") else 2,
                "resolution": args.resolution, "options": args.options,
                "version": getattr(mlsrk, "__version__", "unknown")})
    rec.setdefault("wall_scope", "Simulation.advance calls only (+ reading positions at output "
                                 "times); excludes construction, particle seeding, hydrostatic init")
    emit(rec)


if __name__ == "__main__":
    main()
