"""Running a scene to files: results (VTKHDF frames), periodic checkpoints and resume,
through Simulation.run (the one run loop) and public methods only.

Frame k is written at time k/fps exactly (k counted from t = 0, Simulation.frame_times),
whether the run started from the scene or from a checkpoint: a resumed run makes the same
advance() calls from the same state as an uninterrupted one, so it gives the same bits at
the same thread count."""

from __future__ import annotations

import errno
import os
import uuid
from dataclasses import dataclass

from .checkpoint import CheckpointError, load_checkpoint, read_checkpoint_meta, save_checkpoint
from .output import FrameWriter
from .simulation import RunSummary

__all__ = ["RunFiles", "run_scene", "output_paths", "check_name", "check_out_dir"]


@dataclass
class RunFiles:
    results: str
    checkpoint: str
    summary: RunSummary
    resumed_from: float | None = None


def check_name(name, what: str = "scene name") -> str:
    """A scene name becomes file names in the output folder: it must be a plain name, not
    a path (no '/', no '..', not absolute), so that nothing is written outside --out."""
    bad = (not isinstance(name, str) or not name.strip() or name in (".", "..")
           or any(c in name for c in ("/", "\\", "\0", os.sep)) or (os.altsep and os.altsep in name)
           or name.startswith((".", "-")) or len(name) > 200 or os.path.isabs(name))
    if bad:
        raise ValueError(f"{what} must be a plain file name (letters, digits, '_', '-', '.'; no "
                         f"folder separators, not starting with '.' or '-'), got {name!r}: "
                         f"output files are OUT/NAME.vtkhdf and stay inside the output folder")
    return name


def check_out_dir(out_dir) -> str:
    """The output folder: an existing folder, or one that can be created (not a file)."""
    if not isinstance(out_dir, (str, os.PathLike)) or not os.fspath(out_dir):
        raise ValueError(f"out_dir must be a folder path, got {out_dir!r}")
    out_dir = os.fspath(out_dir)
    if os.path.exists(out_dir):
        if not os.path.isdir(out_dir):
            raise NotADirectoryError(errno.ENOTDIR, "the output folder is a file", out_dir)
        if not os.access(out_dir, os.W_OK | os.X_OK):
            raise PermissionError(errno.EACCES, "the output folder is not writable", out_dir)
        return out_dir
    parent = os.path.dirname(os.path.abspath(out_dir))
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        raise NotADirectoryError(errno.ENOTDIR, f"cannot create the output folder: {parent} "
                                                f"is a file", out_dir)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise PermissionError(errno.EACCES, f"cannot create the output folder: {parent} is not "
                                            f"writable", out_dir)
    return out_dir


def output_paths(out_dir: str, name: str) -> tuple:
    """OUT/NAME.vtkhdf (results: the extension that pyvista and ParaView recognise) and
    OUT/NAME.checkpoint.h5."""
    return (os.path.join(out_dir, f"{name}.vtkhdf"),
            os.path.join(out_dir, f"{name}.checkpoint.h5"))


def run_scene(scene, *, resolution: float = 1.0, until: float | None = None,
              fps: float | None = None, out_dir: str = "mlsrk_out", threads: int | None = None,
              progress: bool = True, checkpoint_every: int | None = None,
              resume: str | bool = False, log=print, comm=None) -> RunFiles:
    """Runs `scene` (a scene_file.Scene) to `until` (default: its end_time), writing
    OUT/NAME.vtkhdf and OUT/NAME.checkpoint.h5 (every `checkpoint_every` frames and at the
    end). resume=True (or a checkpoint path) continues from the checkpoint: resolution and
    fps are taken from it, the results file is cut back to the checkpoint's frames and
    extended.

    Every argument, the scene, the checkpoint and the time, frame and disk budgets are
    checked before any file is touched (the output folder is created only then); another
    run writing the same results holds its lock and makes this one refuse.

    comm: an mpi4py communicator to split the run over (mlsrk.distributed): every process
    runs this function; rank 0 alone writes the results, the checkpoints and the log.
    A checkpoint holds the whole state, so a distributed run resumes on any number of
    processes (one included) and the other way round."""
    from . import _validate

    resolution = _validate.positive("resolution", resolution)
    if until is not None:
        until = _validate.positive("until", until)
    if fps is not None:
        fps = _validate.positive("fps", fps)
    name = check_name(scene.name)
    out_dir = check_out_dir(out_dir)
    results, ckpt = output_paths(out_dir, name)
    fields = scene.output.get("fields")
    every = scene.output.get("checkpoint_every", 10) if checkpoint_every is None else checkpoint_every
    every = _validate.integer("checkpoint_every", every, lo=0)
    meta0 = None
    if resume:
        if isinstance(resume, (str, os.PathLike)):
            ckpt = os.fspath(resume)
        elif resume is not True:
            raise ValueError(f"resume must be True or a checkpoint path, got {resume!r}")
        if not os.path.isfile(ckpt):
            raise FileNotFoundError(errno.ENOENT, "no checkpoint to resume from", ckpt)
        meta0 = read_checkpoint_meta(ckpt)["meta"]
        missing = [k for k in ("scene", "resolution", "fps", "frame_index", "frames_written",
                               "results") if k not in meta0]
        if missing:
            raise CheckpointError(f"{ckpt}: not a checkpoint of `mlsrk run` (its meta lacks "
                                  f"{', '.join(missing)})")
        if meta0.get("scene") != scene.name:
            raise ValueError(f"checkpoint {ckpt} is of scene {meta0.get('scene')!r}, not "
                             f"{scene.name!r}")
        try:
            resolution = _validate.positive("resolution", meta0["resolution"])
            fps0 = _validate.positive("fps", meta0["fps"])
            _validate.integer("frame_index", meta0["frame_index"], lo=0)
            _validate.integer("frames_written", meta0["frames_written"], lo=1)
            check_name(os.path.splitext(str(meta0["results"]))[0], "results name")
        except ValueError as e:
            raise CheckpointError(f"{ckpt}: damaged checkpoint meta: {e}") from None
        if fps is not None and abs(fps - fps0) > 1e-12 * fps:
            raise ValueError(f"--fps {fps} differs from the checkpoint's {fps0}: frame "
                             f"times must stay on one grid to resume")
        fps = fps0
        # The results file lives next to the checkpoint (the folder may have moved).
        results = os.path.join(os.path.dirname(os.path.abspath(ckpt)), meta0["results"])
    fps = float(scene.output.get("fps", 30.0) if fps is None else fps)
    until = float(scene.end_time if until is None else until)

    sim = scene.build(resolution=resolution, threads=threads, comm=comm)
    root = sim.is_root
    if not root:
        log = lambda *a, **k: None  # noqa: E731 (one log, rank 0's)
    frame = sim.frame_bytes(fields)  # checks the field names
    run_id = uuid.uuid4().hex
    if meta0 is not None:
        load_checkpoint(sim, ckpt)  # checks every array before the simulation takes it
        if not os.path.isfile(results):
            raise FileNotFoundError(errno.ENOENT, f"the results file of checkpoint {ckpt} is "
                                                  f"missing", results)
        from .output import read_results
        res = read_results(results)
        have = res.attributes.get("run_id")
        if have is not None and meta0.get("run_id") is not None and have != meta0["run_id"]:
            raise CheckpointError(f"{ckpt}: belongs to another run than {results} (that file was "
                                  f"written again since); run without --resume")
        if meta0["frames_written"] > res.num_frames:
            raise CheckpointError(f"{ckpt}: covers {meta0['frames_written']} frames but "
                                  f"{results} holds {res.num_frames}; run without --resume")
        run_id = meta0.get("run_id", run_id)
    sim.check_scene()
    if until <= sim.time * (1 + 1e-12):
        raise ValueError(f"end time {until} s is not after the current time {sim.time} s")
    todo = sim.frame_times(until, fps)  # checks the time and frame budgets
    from .output import check_disk_space
    os.makedirs(out_dir, exist_ok=True)
    check_disk_space(results, frame * (len(todo) + 1) + 2 * frame * 2, what="run's results "
                     f"({len(todo)} frames) and checkpoint")

    attributes = {"scene": scene.describe(), "fps": fps, "resolution": resolution,
                  "run_id": run_id}
    if meta0 is not None:
        output = FrameWriter.reopen(results, keep_frames=meta0["frames_written"]) if root else results
        log(f"mlsrk: resuming '{scene.name}' from {ckpt} at t = {sim.time:.6g} s, step "
            f"{sim.steps}, frame {meta0['frames_written']}")
    else:
        output = results
    log(f"mlsrk: scene '{scene.name}', {sim.num_particles} particles, {sim.dim}D, "
        f"{sim.threads} threads, spacing {sim.spacing:.4g} m, until t = {until:g} s")

    k_done = meta0["frame_index"] if meta0 is not None else 0

    def checkpoint(sim, event):
        """Every `every` frames and after the last: the state and where the run is."""
        nonlocal k_done
        k_done = event.index if event.index is not None else k_done
        if not root:
            return
        if event.last or (every and event.frames_written % every == 0):
            save_checkpoint(sim, ckpt, {
                "scene": scene.name, "scene_file": scene.file, "resolution": resolution,
                "fps": fps, "frame_index": k_done, "frames_written": event.frames_written,
                "results": os.path.basename(results), "run_id": run_id})

    t0 = sim.time
    summary = sim.run(until, fps=fps, output=output, fields=fields, on_frame=checkpoint,
                      attributes=attributes, progress=scene.name if progress else False)
    return RunFiles(results, ckpt, summary, None if meta0 is None else t0)
