"""Command line: `mlsrk run | scenes | render | info | export | sweep` (also `python -m mlsrk`).

`mlsrk run` without arguments runs the built-in default scene and writes, into
./mlsrk_out, the results (default.vtkhdf: opens in ParaView and pyvista), a checkpoint and a
preview movie (default.gif) plus a picture of the last frame (default.png)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings

EPILOG = """examples:
  mlsrk run                              the default scene -> mlsrk_out/default.{vtkhdf,gif,png}
  mlsrk run dam_break_2d --resolution 2  a built-in scene at twice the particle density
  mlsrk run my_scene.toml --until 0.5    a scene file of your own
  mlsrk run my_scene.toml --resume       continue from mlsrk_out/my_scene.checkpoint.h5
  mlsrk scenes                           list the built-in scenes
  mlsrk scenes galton_board > g.toml     start your own scene from a built-in one
  mlsrk render mlsrk_out/default.vtkhdf --gif movie.gif --color speed
  mlsrk info mlsrk_out/default.vtkhdf
  mlsrk export mlsrk_out/default.vtkhdf --ply ply_frames/
  mlsrk export mlsrk_out/dam_break_3d.vtkhdf --surface meshes/   (splashsurf, 3D)
  mlsrk sweep sand_column_collapse --set solver.cfl=0.2,0.4 --set materials.sand.friction_angle=25,35
                                         4 runs on a local Dask cluster -> mlsrk_sweep/sweep.csv
"""


def _error(msg: str, code: int = 2) -> int:
    print(f"mlsrk: error: {msg}", file=sys.stderr)
    return code


def _number(kind, lo=None, hi=None, lo_open=True):
    """An argparse type: a finite number (or whole number) in the given range."""
    what = "number" if kind is float else "whole number"

    def parse(s):
        try:
            v = kind(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a {what}, got {s!r}") from None
        if kind is float and not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"expected a finite {what}, got {s!r}")
        if lo is not None and (v <= lo if lo_open else v < lo):
            raise argparse.ArgumentTypeError(f"expected a {what} {'>' if lo_open else '>='} {lo}, "
                                             f"got {s!r}")
        if hi is not None and v > hi:
            raise argparse.ArgumentTypeError(f"expected a {what} <= {hi}, got {s!r}")
        return v
    return parse


def _positive(kind):
    return _number(kind, lo=0)


def _load_scene_arg(arg: str):
    from . import scenes
    from .scene_file import load_scene

    if arg.endswith(".toml") or os.path.sep in arg or os.path.isfile(arg):
        return load_scene(arg)
    return scenes.load(arg)


# ----------------------------------------------------------------------------- run
def _cmd_run(args) -> int:
    from ._core import DivergenceError
    from .render import find_ffmpeg, render, render_png
    from .runner import run_scene
    from .scene_file import SceneError

    try:
        scene = _load_scene_arg(args.scene)
    except (SceneError, ValueError, OSError) as e:
        return _error(str(e))

    def last_checkpoint():
        from .runner import output_paths
        try:
            ck = output_paths(args.out, scene.name)[1]
        except (TypeError, ValueError):
            return ""
        return f"; the last checkpoint is {ck} (`--resume` continues)" if os.path.isfile(ck) else ""

    from .distributed import world
    try:
        comm = world()  # MPI.COMM_WORLD under `mpiexec -n P` (P > 1), else None
    except RuntimeError as e:
        return _error(str(e))
    root = comm is None or comm.Get_rank() == 0
    try:
        files = run_scene(scene, resolution=args.resolution, until=args.until, fps=args.fps,
                          out_dir=args.out, threads=args.threads, progress=not args.quiet,
                          checkpoint_every=args.checkpoint_every, resume=args.resume, comm=comm)
    except DivergenceError as e:
        return _error(f"{e}{last_checkpoint()}", 1)
    except KeyboardInterrupt:
        return _error(f"interrupted{last_checkpoint()}", 130)
    except (SceneError, ValueError) as e:
        return _error(str(e))
    except OSError as e:  # disk full (1); missing or unwritable files, another writer (2)
        import errno
        full = e.errno in (errno.ENOSPC, errno.EFBIG, errno.EIO, errno.EDQUOT)
        return _error(f"{e}{last_checkpoint() if full else ''}", 1 if full else 2)
    if not root:
        return 0  # rank 0 reports and renders the preview
    print(files.summary)
    if comm is not None:
        print(f"mlsrk: {comm.Get_size()} MPI processes (mlsrk.distributed)")
    print(f"mlsrk: results    {os.path.abspath(files.results)}  (VTKHDF: ParaView and "
          f"pyvista.read open it, pip install 'mlsrk[viz]' for pyvista; `mlsrk info` describes it)")
    print(f"mlsrk: checkpoint {os.path.abspath(files.checkpoint)}  (`--resume` continues)")
    movie = args.movie or scene.output.get("movie", "gif")
    color = args.color or scene.output.get("color", "material")
    if movie == "mp4" and find_ffmpeg() is None:
        print("mlsrk: no ffmpeg found for an MP4 preview; writing a GIF instead")
        movie = "gif"
    if movie != "none":
        stem = os.path.join(args.out, scene.name)
        try:
            out = render(files.results, color=color, **{movie: f"{stem}.{movie}"})
            png = render_png(files.results, f"{stem}.png", color=color)
        except (ValueError, RuntimeError, OSError) as e:
            return _error(f"the run is saved, but its preview failed: {e}", 1)
        print(f"mlsrk: movie      {os.path.abspath(out[movie])}")
        print(f"mlsrk: picture    {os.path.abspath(png)}  (last frame)")
    return 0


# ----------------------------------------------------------------------------- scenes
def _cmd_scenes(args) -> int:
    from . import scenes
    from .scene_file import SceneError

    if args.name:
        try:
            p = scenes.path(args.name)
        except ValueError as e:
            return _error(str(e))
        with open(p, encoding="utf-8") as f:
            sys.stdout.write(f.read())
        return 0
    names = scenes.names()
    width = max(len(n) for n in names)
    for n in names:
        try:
            s = scenes.load(n)
            line = f"{s.dim}D  {s.description}"
        except SceneError as e:  # a broken built-in must not hide the others
            line = f"(broken: {e})"
        print(f"{n:<{width}}  {line}" + (f"\n{'':<{width}}  {scenes.path(n)}" if args.paths else ""))
    print(f"\nrun one with `mlsrk run NAME`; print its scene file with `mlsrk scenes NAME`")
    return 0


# ----------------------------------------------------------------------------- render
def _cmd_render(args) -> int:
    from .render import render, render_png

    if not os.path.isfile(args.results):
        return _error(f"no results file at {args.results}")
    stem = os.path.splitext(args.results)[0]
    kw = dict(color=args.color, width=args.width, azimuth=args.azimuth,
              elevation=args.elevation, style=args.style)
    try:
        if args.png:
            print(f"mlsrk: picture {os.path.abspath(render_png(args.results, args.png, frame=args.frame, **kw))}")
            if not (args.gif or args.mp4 or args.png_dir):
                return 0
        gif = args.gif
        if gif is None and not (args.mp4 or args.png_dir):
            gif = True
        targets = {}
        if gif:
            targets["gif"] = f"{stem}.gif" if gif is True else gif
        if args.mp4:
            targets["mp4"] = f"{stem}.mp4" if args.mp4 is True else args.mp4
        if args.png_dir:
            targets["png_dir"] = args.png_dir
        out = render(args.results, fps=args.fps, every=args.every, progress=not args.quiet,
                     color_range=args.color_range, **targets, **kw)
    except (ValueError, RuntimeError, OSError) as e:
        return _error(str(e))
    for k, p in out.items():
        print(f"mlsrk: {k:8s} {os.path.abspath(p)}")
    return 0


# ----------------------------------------------------------------------------- info
def _fmt_params(m: dict) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                     for k, v in m.items() if k != "type")


def _cmd_info(args) -> int:
    import h5py

    from .checkpoint import FORMAT as CKPT, read_checkpoint_meta
    from .output import read_results

    p = args.file
    if not os.path.isfile(p):
        return _error(f"no file at {p}")
    try:
        return _info(p, args, h5py, CKPT, read_checkpoint_meta, read_results)
    except (ValueError, KeyError, OSError) as e:
        text = str(e)
        return _error(text if p in text else f"{p}: {text}")


def _info(p, args, h5py, CKPT, read_checkpoint_meta, read_results) -> int:
    try:
        with h5py.File(p, "r") as f:
            is_ckpt = f.attrs.get("format") == CKPT
    except OSError as e:
        return _error(f"{p} is not an HDF5 file (truncated or damaged?): {e}")
    size = os.path.getsize(p) / 1e6
    if is_ckpt:
        a = read_checkpoint_meta(p)
        m = a["meta"]
        print(f"checkpoint  {os.path.abspath(p)}  ({size:.2f} MB)")
        print(f"scene       {m.get('scene')}  ({m.get('scene_file')})")
        print(f"state       {a['dim']}D, {a['num_particles']} particles, t = {a['time']:.6g} s, "
              f"step {a['steps']}")
        print(f"run         resolution {m.get('resolution')}, fps {m.get('fps')}, "
              f"{m.get('frames_written')} frames in {m.get('results')} (next to it)")
        return 0
    res = read_results(p)
    at = res.attributes
    sc = at.get("scene") or {}
    print(f"results     {os.path.abspath(p)}  ({size:.2f} MB, VTKHDF temporal PolyData)")
    if sc:
        print(f"scene       {sc.get('name')}: {sc.get('description')}")
    t = res.times
    npart = res.num_particles
    span = f"t = {t[0]:.4g} .. {t[-1]:.4g} s" if len(t) else "no frames"
    count = (f"{npart.min()}" if len(npart) and npart.min() == npart.max()
             else f"{npart.min()}..{npart.max()}" if len(npart) else "0")
    print(f"frames      {res.num_frames}, {span}, {count} particles, {res.dim}D")
    if at:
        extra = f", resolution {at['resolution']}" if "resolution" in at else ""
        print(f"spacing     {at.get('spacing')} m{extra}; domain {at.get('domain')}")
        names = sc.get("material_names") or []
        for i, m in enumerate(at.get("materials") or []):
            label = names[i] if i < len(names) else f"material {i}"
            print(f"material {i}  {label}: {m.get('type')} ({_fmt_params(m)})")
        pf = at.get("phase_field")
        if pf:
            print(f"phase field {_fmt_params(pf)}")
        cols = at.get("colliders") or []
        if cols:
            kinds = {}
            for c in cols:
                kinds[c.get("shape")] = kinds.get(c.get("shape"), 0) + 1
            print(f"colliders   {len(cols)}: " + ", ".join(f"{v} {k}" for k, v in kinds.items()))
    if res.num_frames:
        f0 = res.frame(0)
        units = {n: i.units for n, i in res.fields.items()}
        fields = ", ".join(f"{n}{list(f0[n].shape[1:]) if f0[n].ndim > 1 else ''} {f0[n].dtype}"
                           + (f" ({units[n]})" if units.get(n) else "")
                           for n in res.field_names)
        print(f"fields      {fields}")
    ck = os.path.splitext(p)[0] + ".checkpoint.h5"
    if os.path.isfile(ck):
        try:
            a = read_checkpoint_meta(ck)
        except (ValueError, OSError) as e:
            print(f"checkpoint  {ck}: unreadable ({e})")
            return 0
        print(f"checkpoint  {ck} at t = {a['time']:.6g} s (`mlsrk run {sc.get('name', 'SCENE')} "
              f"--resume` continues)")
    if args.json:
        print(json.dumps(at, indent=2))
    return 0


# ----------------------------------------------------------------------------- export
def _cmd_export(args) -> int:
    from .export import export_ply
    from .surface import export_surfaces

    if not os.path.isfile(args.results):
        return _error(f"no results file at {args.results}")
    if not (args.ply or args.surface):
        return _error("export needs --ply DIR (point clouds) and/or --surface DIR (meshes)")
    try:
        if args.ply:
            paths = export_ply(args.results, args.ply, binary=not args.ascii, every=args.every)
            print(f"mlsrk: {len(paths)} PLY point files ({'ASCII' if args.ascii else 'binary'}) "
                  f"in {os.path.abspath(args.ply)}")
        if args.surface:
            paths = export_surfaces(args.results, args.surface, fmt=args.format,
                                    every=args.every, per_material=args.per_material)
            print(f"mlsrk: {len(paths)} {args.format.upper()} surface meshes in "
                  f"{os.path.abspath(args.surface)}")
    except (ValueError, RuntimeError, OSError) as e:
        return _error(str(e))
    return 0


# ----------------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    from .coloring import COLOR_RANGES
    from .render import COLORS, MAX_WIDTH, MIN_WIDTH, STYLES
    from .surface import SURFACE_FORMATS

    parser = argparse.ArgumentParser(
        prog="mlsrk", formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EPILOG,
        description="MLSRK particle simulator for multiphase continua (fluids and solids).")
    parser.add_argument("--version", action="version",
                        version=f"mlsrk {__import__('mlsrk').__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    run = sub.add_parser("run", help="run a built-in scene or a scene file",
                         description="Run a scene: a built-in NAME (see `mlsrk scenes`) or a "
                                     "SCENE.toml file. Writes OUT/NAME.vtkhdf (results), "
                                     "OUT/NAME.checkpoint.h5, a preview movie and a picture. "
                                     "Under `mpiexec -n P` (pip install 'mlsrk[mpi]') one run "
                                     "is split over the P processes (docs/distributed.md).")
    run.add_argument("scene", nargs="?", default="default",
                     help="built-in scene name or path to a .toml scene file (default: default)")
    run.add_argument("--resolution", type=_positive(float), default=1.0,
                     help="particle density scale: spacing / RESOLUTION (default 1; 2 gives "
                          "2^dim times the particles)")
    run.add_argument("--until", type=_positive(float), default=None, metavar="T",
                     help="end time in s (default: the scene's end_time)")
    run.add_argument("--fps", type=_positive(float), default=None,
                     help="frames per simulated second (default: the scene's, 30)")
    run.add_argument("--out", default="mlsrk_out", help="output folder (default mlsrk_out)")
    run.add_argument("--threads", type=_positive(int), default=None,
                     help="OpenMP threads (default: all cores; more than the cores are capped)")
    run.add_argument("--checkpoint-every", type=_number(int, 0, lo_open=False), default=None,
                     metavar="N",
                     help="frames between checkpoints (0: only at the end; default: the "
                          "scene's, 10)")
    run.add_argument("--resume", nargs="?", const=True, default=False, metavar="CHECKPOINT",
                     help="continue from OUT/NAME.checkpoint.h5 (or CHECKPOINT); the results "
                          "file is cut back to the checkpoint and extended")
    run.add_argument("--movie", choices=("gif", "mp4", "none"), default=None,
                     help="preview movie (default: the scene's, gif)")
    run.add_argument("--color", choices=COLORS, default=None,
                     help="colour of the preview (default: the scene's)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=_cmd_run)

    sc = sub.add_parser("scenes", help="list the built-in scenes (or print one's file)",
                        description="List the built-in scenes with a one-line description, "
                                    "or print the scene file of NAME.")
    sc.add_argument("name", nargs="?", help="print this scene's TOML (to copy and edit)")
    sc.add_argument("--paths", action="store_true", help="also print where the files are")
    sc.set_defaults(func=_cmd_scenes)

    rd = sub.add_parser("render", help="pictures and movies of a results file",
                        description="Render a results file to a GIF (default: next to it), "
                                    "an MP4 (needs ffmpeg), PNG frames or one PNG.")
    rd.add_argument("results", help="results file (OUT/NAME.vtkhdf, or an older .h5)")
    rd.add_argument("--gif", nargs="?", const=True, default=None, metavar="PATH",
                    help="write a GIF (default path: RESULTS with .gif)")
    rd.add_argument("--mp4", nargs="?", const=True, default=None, metavar="PATH",
                    help="write an MP4 with ffmpeg (default path: RESULTS with .mp4)")
    rd.add_argument("--png-dir", default=None, metavar="DIR", help="write frame_NNNNN.png files")
    rd.add_argument("--png", default=None, metavar="PATH", help="write one frame (--frame) as PNG")
    rd.add_argument("--frame", type=_number(int), default=-1,
                    help="frame for --png, from 0 (default: -1, the last)")
    rd.add_argument("--color", choices=COLORS, default=None,
                    help="colour by material, speed, pressure or concentration (default: the "
                         "scene's choice)")
    rd.add_argument("--color-range", choices=COLOR_RANGES, default="frame",
                    help="colour range from each frame's percentiles (default) or fixed over "
                         "the whole run")
    rd.add_argument("--style", choices=STYLES, default="splats",
                    help="3D: lit spheres (default) or a surface over each fluid (splashsurf)")
    rd.add_argument("--width", type=_number(int, MIN_WIDTH, MAX_WIDTH, lo_open=False), default=720,
                    help=f"image width in px ({MIN_WIDTH} to {MAX_WIDTH})")
    rd.add_argument("--fps", type=_number(float, 0, 1000), default=None,
                    help="movie frame rate (default: the run's, at most 30)")
    rd.add_argument("--every", type=_positive(int), default=1, help="use every N-th frame")
    rd.add_argument("--azimuth", type=_number(float), default=-60.0, help="3D camera azimuth (degrees)")
    rd.add_argument("--elevation", type=_number(float, -90, 90, lo_open=False), default=25.0,
                    help="3D camera elevation (degrees, -90 to 90)")
    rd.add_argument("--quiet", action="store_true", help="no progress bar")
    rd.set_defaults(func=_cmd_render)

    inf = sub.add_parser("info", help="what a results or checkpoint file holds",
                         description="Describe a results file (scene, frames, times, "
                                     "particles, materials, fields) or a checkpoint.")
    inf.add_argument("file", help="results (.vtkhdf, older .h5) or checkpoint (.checkpoint.h5) file")
    inf.add_argument("--json", action="store_true", help="also print the stored scene as JSON")
    inf.set_defaults(func=_cmd_info)

    ex = sub.add_parser("export", help="per-frame PLY point clouds or surface meshes "
                                       "(Blender, Houdini, ParaView)",
                        description="Write each frame as a PLY point cloud with positions, "
                                    "velocity, speed, pressure, J, material and id (integers "
                                    "stay integers), and/or as surface meshes reconstructed "
                                    "with splashsurf (3D runs).")
    ex.add_argument("results", help="results file (OUT/NAME.vtkhdf, or an older .h5)")
    ex.add_argument("--ply", default=None, metavar="DIR", help="folder for NAME_NNNNN.ply points")
    ex.add_argument("--surface", default=None, metavar="DIR",
                    help="folder for NAME_fluid_NNNNN.obj surfaces (3D; needs pysplashsurf)")
    ex.add_argument("--format", choices=SURFACE_FORMATS, default="obj",
                    help="surface mesh format (default obj)")
    ex.add_argument("--per-material", action="store_true",
                    help="also one surface per material (NAME_MATERIAL_NNNNN)")
    ex.add_argument("--ascii", action="store_true", help="ASCII PLY (default: binary)")
    ex.add_argument("--every", type=_positive(int), default=1, help="export every N-th frame")
    ex.set_defaults(func=_cmd_export)

    from .sweeps import add_parser as add_sweep_parser  # `mlsrk sweep` lives in sweeps.py
    add_sweep_parser(sub, _positive(float), _positive(int))
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"mlsrk: warning: {message}", file=sys.stderr if file is None else file)


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    shown = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        return args.func(args)
    except KeyboardInterrupt:
        return _error("interrupted", 130)
    except BrokenPipeError:  # `mlsrk scenes | head`
        return 0
    finally:
        warnings.showwarning = shown


if __name__ == "__main__":
    sys.exit(main())
