"""Scene files: a TOML description of a simulation (domain, spacing, solver options,
materials, bodies, colliders, output) that `mlsrk run SCENE.toml` runs.

Every mistake raises a SceneError whose message names the file, the key path (e.g.
``materials.rubber.poisson_ratio`` or ``bodies[2].radius``, array indices from 0) and what
was expected; unknown keys are errors. The layout, with every key (defaults in
parentheses)::

    name = "my_scene"            # (the file's stem)
    description = "one line"     # ("")
    dim = 2                      # 2 or 3, required
    spacing = 0.01               # particle spacing Δx (m) at --resolution 1; or instead
    # resolution = 100           # particles across the domain's first axis
    end_time = 1.0               # s, required

    [domain]                     # optional: without it space is unbounded (no walls)
    lo = [0, 0]                  # m, required
    hi = [1, 0.6]                # m, required
    walls = "separate"           # "separate", "slip", "sticky" or "none"
    wall_friction = 0.0          # Coulomb μ ≥ 0
    periodic = [false, false]    # per axis

    [solver]                     # all optional
    gravity = [0, -9.81]         # m/s² (default −9.81 along the last axis)
    blending = 0.98              # ... and every solver parameter of mlsrk.Simulation but
                                 # spacing (docs/parameters.md: defaults, ranges, units)

    [materials.water]            # one table per material; the name is yours
    type = "Fluid"               # a material class of mlsrk by name: Fluid, NeoHookean,
    density = 1000.0             # ... and any added later; the other keys are that
    bulk_modulus = 2.0e6         # class's parameters (see its docstring)

    [materials.wet_sand]         # a Mixture names its phases among the other materials
    type = "Mixture"
    phases = ["sand", "water"]
    rule = "linear"

    [phase_field]                # optional: Cahn–Hilliard evolution of the concentrations
    kappa = 1e-6                 # keys of mlsrk.PhaseField (kappa and mobility required)
    mobility = 0.05
    free_energy = "quadratic"

    [[bodies]]                   # one table per body filled with particles
    material = "water"           # a name from [materials], required
    shape = "box"                # box (lo, hi), sphere (center, radius), cylinder
                                 # (center, radius, height, axis; 2D: center, radius),
                                 # mesh (3D: file, scale, translate; OBJ or STL)
    velocity = [0, 0]            # initial velocity (m/s)
    hydrostatic = false          # start fluid at hydrostatic pressure (under the fluid lying on it)
    jitter = 0.0                 # lattice jitter in spacings, [0, 0.5)
    seed = 0
    kinematic = false            # moves with its initial velocity forever
    concentration = [1, 0]       # Mixture materials: initial phase fractions (Σ = 1)
    formulation = "updated"      # or "lagrangian": shape functions on the positions the
                                 # particles start at (NeoHookean solids that stretch far;
                                 # Simulation.add, docs/design.md §12)

    [[colliders]]                # obstacles
    shape = "sphere"             # plane (point, normal), box (lo, hi), sphere (center or
    center = [0.5, 0.3]          # centers = [[..], ..] for several, radius), cylinder
    radius = 0.05                # (center(s), radius, height, axis)
    contact = "slip"             # "sticky", "slip" or "separate"
    friction = 0.0
    velocity = [0, 0]            # m/s, prescribed translation
    inside = false               # true: a container holding the particles

    [output]
    fps = 30.0                   # frames per simulated second
    fields = ["velocity", ...]   # per-particle fields written (default: all)
    checkpoint_every = 10        # frames between checkpoints (0: only at the end)
    movie = "gif"                # preview after `mlsrk run`: "gif", "mp4" or "none"
    color = "material"           # material, speed, pressure or concentration

Mesh files are read relative to the scene file; meshes must be closed (watertight):
particles fill the inside by ray casting.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from dataclasses import dataclass, field

import numpy as np

from . import _validate

__all__ = ["SceneError", "Scene", "load_scene", "parse_scene", "material_types",
           "register_material"]

try:  # Python ≥ 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as _toml


class SceneError(ValueError):
    """A mistake in a scene file: ``file``, ``key`` (dotted path) and the message."""

    def __init__(self, file: str, key: str, message: str):
        self.file, self.key, self.message = file, key, message
        where = f"{file}: {key}: " if key else f"{file}: "
        super().__init__(where + message)


_REQUIRED = object()


def _strip(message: str, key: str) -> str:
    """A message that starts with the key it is reported under, without that prefix."""
    return message[len(key) + 2:] if key and message.startswith(key + ": ") else message
_REGISTERED: dict = {}


def register_material(name: str, cls) -> None:
    """Makes material class `cls` available to scene files as ``type = name`` (classes
    exported by mlsrk are found by their own name without this)."""
    _REGISTERED[name] = cls


def material_types() -> dict:
    """Material classes a scene file can name: the dataclasses exported by mlsrk that
    describe themselves to the core (``to_core``), plus registered ones."""
    import mlsrk

    out = {}
    for name in getattr(mlsrk, "__all__", dir(mlsrk)):
        obj = getattr(mlsrk, name, None)
        if (isinstance(obj, type) and dataclasses.is_dataclass(obj) and hasattr(obj, "to_core")
                and name != "PhaseField"):
            out[name] = obj
    out.update(_REGISTERED)
    return out


# ----------------------------------------------------------------------------- tables
def _kind(value) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


class _Table:
    """A TOML table being read: every key read is marked, leftovers are unknown keys."""

    def __init__(self, data, path: str, file: str):
        self.data, self.path, self.file = data, path, file
        self.used: set = set()

    def key(self, k) -> str:
        return f"{self.path}.{k}" if self.path else str(k)

    def error(self, k, message):
        return SceneError(self.file, self.key(k) if k is not None else self.path, message)

    def has(self, k) -> bool:
        return k in self.data

    def raw(self, k, default=_REQUIRED):
        self.used.add(k)
        if k not in self.data:
            if default is _REQUIRED:
                # A misspelling of it is the likely cause: name the key the file has instead.
                close = _validate.closest(k, self.data)
                hint = f"; the file has {self.key(close)!r}: did you mean {str(k)!r}?" if close else ""
                raise self.error(k, "missing (required)" + hint)
            return default
        return self.data[k]

    def number(self, k, default=_REQUIRED, *, lo=None, hi=None, lo_open=False, hi_open=False,
               integer=False):
        v = self.raw(k, default)
        if v is default and k not in self.data:
            return v
        want = "an integer" if integer else "a number"
        if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not isinstance(v, int)):
            raise self.error(k, f"expected {want}, got {_kind(v)} ({v!r})")
        if not math.isfinite(v):
            raise self.error(k, f"expected a finite number, got {v!r}")
        if lo is not None and (v <= lo if lo_open else v < lo):
            raise self.error(k, f"expected {'>' if lo_open else '>='} {lo}, got {v!r}")
        if hi is not None and (v >= hi if hi_open else v > hi):
            raise self.error(k, f"expected {'<' if hi_open else '<='} {hi}, got {v!r}")
        return v

    def boolean(self, k, default=_REQUIRED):
        v = self.raw(k, default)
        if not isinstance(v, bool):
            raise self.error(k, f"expected true or false, got {_kind(v)} ({v!r})")
        return v

    def string(self, k, default=_REQUIRED, *, choices=None):
        v = self.raw(k, default)
        if v is None and default is None and k not in self.data:
            return None
        if not isinstance(v, str):
            raise self.error(k, f"expected a string, got {_kind(v)} ({v!r})")
        if choices is not None and v not in choices:
            raise self.error(k, f"expected one of {', '.join(map(repr, choices))}, got {v!r}")
        return v

    def vector(self, k, n, default=_REQUIRED):
        v = self.raw(k, default)
        if v is default and k not in self.data:
            return v
        if (not isinstance(v, list) or len(v) != n
                or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v)):
            raise self.error(k, f"expected an array of {n} numbers, got {v!r}")
        if not all(math.isfinite(x) for x in v):
            raise self.error(k, f"expected finite numbers, got {v!r}")
        return [float(x) for x in v]

    def vectors(self, k, n):
        v = self.raw(k)
        if not isinstance(v, list) or not v:
            raise self.error(k, f"expected a non-empty array of points ({n} numbers each), "
                                f"got {v!r}")
        out = []
        for i, p in enumerate(v):
            if (not isinstance(p, list) or len(p) != n
                    or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in p)):
                raise SceneError(self.file, f"{self.key(k)}[{i}]",
                                 f"expected an array of {n} numbers, got {p!r}")
            out.append([float(x) for x in p])
        return out

    def booleans(self, k, n, default=_REQUIRED):
        v = self.raw(k, default)
        if v is default and k not in self.data:
            return v
        if not isinstance(v, list) or len(v) != n or not all(isinstance(x, bool) for x in v):
            raise self.error(k, f"expected an array of {n} booleans, got {v!r}")
        return v

    def strings(self, k, default=_REQUIRED, *, choices=None):
        v = self.raw(k, default)
        if v is default and k not in self.data:
            return v
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise self.error(k, f"expected an array of strings, got {v!r}")
        if choices is not None:
            bad = [x for x in v if x not in choices]
            if bad:
                raise self.error(k, f"unknown entries {bad}; expected some of {list(choices)}")
        return v

    def table(self, k, required=False):
        v = self.raw(k, _REQUIRED if required else None)
        if v is None:
            return None
        if not isinstance(v, dict):
            raise self.error(k, f"expected a table ([{self.key(k)}]), got {_kind(v)}")
        return _Table(v, self.key(k), self.file)

    def tables(self, k):
        v = self.raw(k, [])
        if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
            raise self.error(k, f"expected an array of tables ([[{self.key(k)}]]), got {_kind(v)}")
        return [_Table(x, f"{self.key(k)}[{i}]", self.file) for i, x in enumerate(v)]

    def done(self):
        unknown = [k for k in self.data if k not in self.used]
        if unknown:
            allowed = ", ".join(sorted(self.used)) or "none"
            close = _validate.closest(unknown[0], self.used)
            hint = f"did you mean {close!r}? " if close else ""
            raise self.error(unknown[0], f"unknown key ({hint}allowed here: {allowed})")


# ----------------------------------------------------------------------------- scene
@dataclass
class Scene:
    """A parsed scene file; ``build()`` makes the Simulation."""

    name: str
    file: str
    text: str
    description: str
    dim: int
    spacing: float
    end_time: float
    domain: dict | None
    solver: dict
    materials: dict               # name -> material object
    bodies: list                  # dicts: shape (mlsrk.shapes), material, options
    colliders: list               # dicts: shapes, options
    output: dict = field(default_factory=dict)

    def build(self, resolution: float = 1.0, threads: int | None = None, comm=None):
        """The Simulation of this scene at `resolution` (spacing / resolution); comm: an
        mpi4py communicator to run it over (Simulation's comm)."""
        from .simulation import Simulation

        resolution = _validate.positive("resolution", resolution)
        kw = dict(self.solver)
        if self.domain is not None:
            d = self.domain
            kw.update(domain=(d["lo"], d["hi"]), periodic=d["periodic"],
                      walls=d["walls"], wall_friction=d["wall_friction"])
        else:
            kw.update(walls=None)
        try:
            sim = Simulation(dim=self.dim, spacing=self.spacing / resolution, threads=threads,
                             comm=comm, **kw)
        except ValueError as e:
            raise SceneError(self.file, "", str(e)) from None
        hydrostatic = []
        for b in self.bodies:
            try:
                group = sim.add(b["shape"], self.materials[b["material"]], velocity=b["velocity"],
                                jitter=b["jitter"], seed=b["seed"], kinematic=b["kinematic"],
                                concentration=b["concentration"], name=b["key"],
                                formulation=b["formulation"])
            except ValueError as e:
                raise SceneError(self.file, b["key"], _strip(str(e), b["key"])) from None
            if b["hydrostatic"]:
                hydrostatic.append(group)
        # After every body: a layer's surface pressure is the weight of those on it.
        if hydrostatic:
            sim.set_hydrostatic(hydrostatic)
        for c in self.colliders:
            for j, shape in enumerate(c["shapes"]):
                label = c["key"] if len(c["shapes"]) == 1 else f"{c['key']}.centers[{j}]"
                try:
                    sim.add_collider(shape, contact=c["contact"], friction=c["friction"],
                                     velocity=c["velocity"], inside=c["inside"], name=label)
                except ValueError as e:
                    raise SceneError(self.file, c["key"], str(e)) from None
        try:
            sim.check_scene()  # bodies inside colliders, colliders too fast, phase field cost
        except ValueError as e:
            msg = str(e)
            m = re.match(r"(bodies\[\d+\]|colliders\[\d+\])", msg)
            key = m.group(1) if m else ("phase_field" if "phase field" in msg else "")
            raise SceneError(self.file, key, _strip(msg, key)) from None
        return sim

    def material_names(self) -> list:
        """The scene's material names in the simulation's material order (index k of the
        ``material`` field is material_names()[k]). Simulation numbers materials as bodies
        first use them, a Mixture after its phases, equal materials once, which is not
        the order of the [materials] tables."""
        from .materials import Mixture

        index: dict = {}
        names: list = []

        def visit(material):
            if material in index:
                return
            if isinstance(material, Mixture):
                for phase in material.phases:
                    visit(phase)
            index[material] = len(names)
            names.append(next(n for n, m in self.materials.items() if m == material))

        for b in self.bodies:
            visit(self.materials[b["material"]])
        return names

    def describe(self) -> dict:
        return {"name": self.name, "description": self.description, "file": self.file,
                "material_names": self.material_names(), "output": dict(self.output),
                "toml": self.text}


def load_scene(path) -> Scene:
    """Reads and checks a scene file (see the module docs for its layout)."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            text = f.read().decode("utf-8")
    except OSError as e:
        raise SceneError(path, "", f"cannot read the scene file: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise SceneError(path, "", f"not UTF-8 text: {e}") from None
    return parse_scene(text, path)


def parse_scene(text: str, file: str = "<scene>") -> Scene:
    """Parses scene TOML `text`; `file` names it in errors and anchors mesh paths."""
    try:
        data = _toml.loads(text)
    except _toml.TOMLDecodeError as e:
        raise SceneError(file, "", f"not valid TOML: {e}") from None
    top = _Table(data, "", file)
    stem = os.path.splitext(os.path.basename(file))[0]
    name = top.string("name", stem)
    from .runner import check_name
    try:
        check_name(name)
    except ValueError as e:
        raise top.error("name", str(e)) from None
    description = top.string("description", "")
    dim = top.number("dim", integer=True)
    if dim not in (2, 3):
        raise top.error("dim", f"expected 2 or 3, got {dim!r}")
    end_time = top.number("end_time", lo=0.0, lo_open=True)

    dom = top.table("domain")
    domain = None
    if dom is not None:
        lo, hi = dom.vector("lo", dim), dom.vector("hi", dim)
        for k in range(dim):
            if not hi[k] > lo[k]:
                raise dom.error("hi", f"expected hi > lo on every axis, got lo={lo}, hi={hi} "
                                      f"(axis {k})")
        walls = dom.string("walls", "separate", choices=("separate", "slip", "sticky", "none"))
        domain = {"lo": lo, "hi": hi, "walls": None if walls == "none" else walls,
                  "wall_friction": dom.number("wall_friction", 0.0, lo=0.0),
                  "periodic": dom.booleans("periodic", dim, [False] * dim)}
        dom.done()

    if top.has("spacing") and top.has("resolution"):
        raise top.error("resolution", "give either spacing or resolution, not both")
    if top.has("resolution"):
        if domain is None:
            raise top.error("resolution", "needs a [domain] (particles across its first axis); "
                                          "give spacing instead")
        n = top.number("resolution", integer=True, lo=1)
        spacing = (domain["hi"][0] - domain["lo"][0]) / n
    else:
        spacing = top.number("spacing", lo=0.0, lo_open=True)

    solver = {}
    sol = top.table("solver")
    if sol is not None:
        if sol.has("gravity"):
            solver["gravity"] = sol.vector("gravity", dim)
        from .parameters import SOLVER_PARAMETERS
        for k, row in SOLVER_PARAMETERS.items():
            if k == "spacing" or not sol.has(k):
                continue  # spacing is a top-level key (it scales with --resolution)
            if row["kind"] == "bool":
                solver[k] = sol.boolean(k)
            elif row["kind"] == "choice":
                solver[k] = sol.string(k, choices=tuple(row["choices"]))
            else:
                finite = math.isfinite(row["hi"])
                solver[k] = sol.number(k, lo=row["lo"], lo_open=row["lo_open"],
                                       hi=row["hi"] if finite else None, hi_open=row["hi_open"],
                                       integer=row["kind"] == "int")
        sol.done()
        # The Simulation checks ranges (e.g. blending ≤ 1); report them with the key.
        from .simulation import Simulation
        try:
            Simulation(dim=dim, spacing=spacing, **solver)
        except ValueError as e:
            key = str(e).split()[0]
            raise SceneError(file, f"solver.{key}" if key in solver else "solver", str(e)) from None

    mats = top.table("materials", required=True)
    materials = {}
    mixtures = [m for m in mats.data if isinstance(mats.data[m], dict) and mats.data[m].get("type") == "Mixture"]
    for mname in [m for m in mats.data if m not in mixtures] + mixtures:  # phases first
        materials[mname] = _material(mats, mname, materials)
    if not materials:
        raise mats.error(None, "expected at least one material table ([materials.NAME])")

    phase_field = None
    pft = top.table("phase_field")
    if pft is not None:
        from .phase_field import PhaseField
        params = {f.name for f in dataclasses.fields(PhaseField)}
        kwargs = {}
        for k in pft.data:
            if k not in params:
                raise pft.error(k, f"unknown key (allowed: {', '.join(sorted(params))})")
            kwargs[k] = pft.raw(k)
        for k in ("kappa", "mobility"):
            if k not in kwargs:
                raise pft.error(k, "missing (required)")
        try:
            phase_field = PhaseField(**kwargs)
        except (ValueError, TypeError) as e:
            key = str(e).split()[0] if str(e) else None
            raise pft.error(key if key in params else None, str(e)) from None
        solver["phase_field"] = phase_field

    bodies = [_body(t, dim, materials, file) for t in top.tables("bodies")]
    if not bodies:
        raise top.error("bodies", "missing: a scene needs at least one [[bodies]] table")
    colliders = [_collider(t, dim) for t in top.tables("colliders")]

    out = top.table("output")
    output = {"fps": 30.0, "fields": None, "checkpoint_every": 10, "movie": "gif",
              "color": "material"}
    if out is not None:
        output["fps"] = out.number("fps", 30.0, lo=0.0, lo_open=True)
        output["fields"] = out.strings("fields", None, choices=FIELDS)
        output["checkpoint_every"] = out.number("checkpoint_every", 10, integer=True, lo=0)
        output["movie"] = out.string("movie", "gif", choices=("gif", "mp4", "none"))
        output["color"] = out.string("color", "material", choices=COLORS)
        out.done()
    top.done()
    return Scene(name=name, file=file, text=text, description=description, dim=dim,
                 spacing=float(spacing), end_time=float(end_time), domain=domain, solver=solver,
                 materials=materials, bodies=bodies, colliders=colliders, output=output)


from .fields import FRAME_FIELDS as FIELDS  # noqa: E402  (the core's field table)
COLORS = ("material", "speed", "pressure", "concentration")


def _material(mats: _Table, name: str, defined: dict | None = None):
    t = mats.table(name)
    types = material_types()
    tname = t.string("type")
    if tname not in types:
        raise t.error("type", f"unknown material type {tname!r}; expected one of "
                              f"{', '.join(sorted(types))}")
    cls = types[tname]
    params = {f.name: f for f in dataclasses.fields(cls)}
    kwargs = {}
    for k in t.data:
        if k == "type":
            continue
        if k not in params:
            raise t.error(k, f"unknown parameter of {tname} (allowed: "
                             f"{', '.join(params)})")
        ann = str(params[k].type)
        v = t.raw(k)
        if tname == "Mixture" and k == "phases":
            names = t.strings(k)
            unknown = [m for m in names if m not in (defined or {}) or m == name]
            if unknown:
                raise t.error(k, f"unknown phase material {unknown[0]!r}; phases name other "
                                 f"(non-mixture) materials of [materials]: {', '.join(defined or {})}")
            v = tuple(defined[m] for m in names)
        elif ann == "bool":
            v = t.boolean(k)
        elif ann in ("float", "int"):
            v = t.number(k, integer=(ann == "int"))
        kwargs[k] = v
    missing = [p for p, f in params.items() if p not in kwargs
               and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    if missing:
        raise t.error(missing[0], f"missing (required by {tname}; its parameters: "
                                  f"{', '.join(params)})")
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as e:
        first = str(e).split()[0] if str(e) else ""
        key = first if first in params else None
        raise t.error(key, str(e)) from None


def _shape(t: _Table, dim: int, base_dir: str, *, allow_mesh: bool, allow_plane: bool,
           multi: bool):
    """Returns a list of shapes (several when `multi` and ``centers`` is given)."""
    from . import colliders as _colliders, mesh as _mesh, shapes as _shapes

    kinds = ["box", "sphere", "cylinder"] + (["mesh"] if allow_mesh else []) \
        + (["plane"] if allow_plane else [])
    kind = t.string("shape", choices=kinds)

    def centers():
        if multi and t.has("centers"):
            if t.has("center"):
                raise t.error("centers", "give either center or centers, not both")
            return t.vectors("centers", dim)
        return [t.vector("center", dim)]

    try:
        if kind == "box":
            return [_shapes.Box(t.vector("lo", dim), t.vector("hi", dim))]
        if kind == "sphere":
            r = t.number("radius", lo=0.0, lo_open=True)
            return [_shapes.Sphere(c, r) for c in centers()]
        if kind == "cylinder":
            r = t.number("radius", lo=0.0, lo_open=True)
            if dim == 2:
                return [_shapes.Cylinder(c, r) for c in centers()]
            h = t.number("height", lo=0.0, lo_open=True)
            axis = t.number("axis", 2, integer=True, lo=0, hi=2)
            return [_shapes.Cylinder(c, r, h, axis) for c in centers()]
        if kind == "plane":
            return [_colliders.Plane(tuple(t.vector("point", dim)), tuple(t.vector("normal", dim)))]
        # mesh
        if dim != 3:
            raise t.error("shape", "mesh bodies need dim = 3 (OBJ/STL triangle meshes)")
        fname = t.string("file")
        path = fname if os.path.isabs(fname) else os.path.join(base_dir, fname)
        scale = t.number("scale", 1.0, lo=0.0, lo_open=True)
        translate = t.vector("translate", 3, [0.0, 0.0, 0.0])
        try:
            return [_mesh.Mesh.load(path, scale=scale, translate=translate)]
        except (OSError, ValueError) as e:
            raise t.error("file", f"{path}: {e}") from None
    except SceneError:
        raise
    except ValueError as e:
        raise t.error(None, str(e)) from None


def _body(t: _Table, dim: int, materials: dict, file: str) -> dict:
    from .simulation import FORMULATIONS
    mat = t.string("material")
    if mat not in materials:
        raise t.error("material", f"unknown material {mat!r}; the scene defines "
                                  f"{', '.join(materials)}")
    base = os.path.dirname(os.path.abspath(file)) if not file.startswith("<") else os.getcwd()
    shapes = _shape(t, dim, base, allow_mesh=True, allow_plane=False, multi=False)
    body = {
        "key": t.path, "material": mat, "shape": shapes[0],
        "velocity": t.vector("velocity", dim, [0.0] * dim),
        "hydrostatic": t.boolean("hydrostatic", False),
        "jitter": t.number("jitter", 0.0, lo=0.0),
        "seed": t.number("seed", 0, integer=True, lo=0),
        "kinematic": t.boolean("kinematic", False),
        "formulation": t.string("formulation", "updated", choices=FORMULATIONS),
    }
    if body["jitter"] >= 0.5:
        raise t.error("jitter", f"expected a number in [0, 0.5), got {body['jitter']!r}")
    body["concentration"] = None
    if t.has("concentration"):
        from .materials import Mixture, concentration_vector
        m = materials[mat]
        if not isinstance(m, Mixture):
            raise t.error("concentration", f"only for Mixture materials; {mat!r} is a "
                                           f"{type(m).__name__}")
        c = t.vector("concentration", m.num_phases)
        try:
            concentration_vector(c, m.num_phases)
        except ValueError as e:
            raise t.error("concentration", str(e)) from None
        body["concentration"] = c
    t.done()
    return body


def _collider(t: _Table, dim: int) -> dict:
    shapes = _shape(t, dim, os.getcwd(), allow_mesh=False, allow_plane=True, multi=True)
    c = {
        "key": t.path, "shapes": shapes,
        "contact": t.string("contact", "slip", choices=("sticky", "slip", "separate")),
        "friction": t.number("friction", 0.0, lo=0.0),
        "velocity": t.vector("velocity", dim, [0.0] * dim),
        "inside": t.boolean("inside", False),
    }
    t.done()
    return c
