"""Running a scene to files: results (VTKHDF frames), periodic checkpoints and resume.

Frame k is written at time k/fps exactly (k counted from t = 0), whether the run started
from the scene or from a checkpoint: a resumed run makes the same advance() calls from
the same state as an uninterrupted one, so it gives the same bits at the same thread
count."""

from __future__ import annotations

import math
import os
import time as _time
from dataclasses import dataclass

from .checkpoint import load_checkpoint, read_checkpoint_meta, save_checkpoint
from .output import FrameWriter
from .simulation import RunSummary

__all__ = ["RunFiles", "run_scene", "frame_times", "output_paths"]


@dataclass
class RunFiles:
    results: str
    checkpoint: str
    summary: RunSummary
    resumed_from: float | None = None


def output_paths(out_dir: str, name: str) -> tuple:
    return (os.path.join(out_dir, f"{name}.h5"), os.path.join(out_dir, f"{name}.checkpoint.h5"))


def frame_times(k_done: int, until: float, fps: float) -> list:
    """(k, t) of the frames after frame k_done up to `until`: t = k/fps, and `until` itself
    last (k = None) when it is not on that grid."""
    last = int(math.floor(until * fps + 1e-9))
    out = [(k, k / fps) for k in range(k_done + 1, last + 1)]
    if (last / fps) < until * (1.0 - 1e-12) and (not out or out[-1][1] < until):
        out.append((None, until))
    return out


def run_scene(scene, *, resolution: float = 1.0, until: float | None = None,
              fps: float | None = None, out_dir: str = "mlsrk_out", threads: int | None = None,
              progress: bool = True, checkpoint_every: int | None = None,
              resume: str | bool = False, log=print) -> RunFiles:
    """Runs `scene` (a scene_file.Scene) to `until` (default: its end_time), writing
    OUT/NAME.h5 and OUT/NAME.checkpoint.h5 (every `checkpoint_every` frames and at the
    end). resume=True (or a checkpoint path) continues from the checkpoint: resolution and
    fps are taken from it, the results file is cut back to the checkpoint's frames and
    extended."""
    os.makedirs(out_dir, exist_ok=True)
    results, ckpt = output_paths(out_dir, scene.name)
    fields = scene.output.get("fields")
    every = scene.output.get("checkpoint_every", 10) if checkpoint_every is None else checkpoint_every
    meta0 = None
    if resume:
        if isinstance(resume, str):
            ckpt = resume
        if not os.path.isfile(ckpt):
            raise FileNotFoundError(f"no checkpoint to resume from at {ckpt}")
        meta0 = read_checkpoint_meta(ckpt)["meta"]
        if meta0.get("scene") != scene.name:
            raise ValueError(f"checkpoint {ckpt} is of scene {meta0.get('scene')!r}, not "
                             f"{scene.name!r}")
        resolution = meta0["resolution"]
        if fps is not None and abs(fps - meta0["fps"]) > 1e-12 * fps:
            raise ValueError(f"--fps {fps} differs from the checkpoint's {meta0['fps']}: frame "
                             f"times must stay on one grid to resume")
        fps = meta0["fps"]
        # The results file lives next to the checkpoint (the folder may have moved).
        results = os.path.join(os.path.dirname(os.path.abspath(ckpt)), meta0["results"])
    fps = float(scene.output.get("fps", 30.0) if fps is None else fps)
    until = float(scene.end_time if until is None else until)

    sim = scene.build(resolution=resolution, threads=threads)
    attributes = {**sim.describe(), "scene": scene.describe(), "fps": fps,
                  "resolution": resolution}
    if meta0 is not None:
        load_checkpoint(sim, ckpt)
        k_done, frames_written = meta0["frame_index"], meta0["frames_written"]
        writer = FrameWriter.reopen(results, keep_frames=frames_written)
        log(f"mlsrk: resuming '{scene.name}' from {ckpt} at t = {sim.time:.6g} s, step "
            f"{sim.steps}, frame {frames_written}")
    else:
        k_done = 0
        writer = FrameWriter(results, sim.dim, attributes=attributes)
        sim._write_frame(writer, fields)
    if until <= sim.time * (1 + 1e-12):
        writer.close()
        raise ValueError(f"end time {until} s is not after the current time {sim.time} s")
    log(f"mlsrk: scene '{scene.name}', {sim.num_particles} particles, {sim.dim}D, "
        f"{sim.threads} threads, spacing {sim.spacing:.4g} m, until t = {until:g} s")

    def meta(k):
        return {"scene": scene.name, "scene_file": scene.file, "resolution": resolution,
                "fps": fps, "frame_index": k, "frames_written": writer.num_frames,
                "results": os.path.basename(results)}

    todo = frame_times(k_done, until, fps)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(todo), unit="frame", desc=scene.name, leave=True,
                   bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} frames "
                              "[{elapsed}<{remaining}{postfix}]")
    steps0, t0, wall0 = sim.steps, sim.time, _time.perf_counter()
    sim.reset_timings()
    k = k_done
    try:
        for i, (kk, t) in enumerate(todo):
            sim._solver.advance(t)
            sim._write_frame(writer, fields)
            k = kk if kk is not None else k
            last = i == len(todo) - 1
            if last or (every and writer.num_frames % every == 0):
                save_checkpoint(sim, ckpt, meta(k))
            if bar is not None:
                bar.set_postfix_str(f"t={sim.time:.3f}s, {sim.steps - steps0} steps")
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        writer.close()
    summary = RunSummary(sim.steps - steps0, len(todo), _time.perf_counter() - wall0,
                         sim.time - t0, sim.timings, results)
    return RunFiles(results, ckpt, summary, None if meta0 is None else t0)
