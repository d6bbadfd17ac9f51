"""Argument checks shared by the public API: every error names the parameter, the value
and what is allowed, e.g. ``poisson_ratio must be in (-1.0, 0.5), got 0.7``.

Wrong values raise ValueError (the scene-file reader and the command line turn them into
one-line errors naming the file and key); numbers given as strings or booleans are
refused rather than converted, and whole numbers are never truncated (``threads=2.7`` is
an error). Checks that a user may mean to pass anyway warn with MlsrkWarning."""

from __future__ import annotations

import math
import numbers
import os
import warnings

import numpy as np


class MlsrkWarning(UserWarning):
    """Something mlsrk accepted but that is probably a mistake (an angle that looks like
    radians, more threads than cores, a time step beyond the stable one, ...)."""


def warn(message: str, stacklevel: int = 3) -> None:
    warnings.warn(message, MlsrkWarning, stacklevel=stacklevel)


def closest(name, candidates) -> str | None:
    """The candidate a misspelt `name` most likely meant (difflib), or None."""
    import difflib
    close = difflib.get_close_matches(str(name), [str(c) for c in candidates], n=1)
    return close[0] if close else None


def unknown_keyword(where: str, name: str, allowed) -> TypeError:
    """The TypeError for a misspelt keyword argument: names it, the closest allowed name,
    and all of them (``Fluid() got an unexpected keyword argument 'bulk_modulous'; did you
    mean 'bulk_modulus'?); allowed: density, bulk_modulus, ...``)."""
    allowed = list(allowed)
    close = closest(name, allowed)
    hint = f" (did you mean {close!r}?)" if close else ""
    return TypeError(f"{where}() got an unexpected keyword argument {name!r}{hint}; "
                     f"allowed: {', '.join(allowed)}")


def keyword_names(function) -> list:
    """The names `function` accepts as keyword arguments (not self, *args or **kwargs)."""
    import inspect
    return [n for n, p in inspect.signature(function).parameters.items()
            if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and n != "self"]


def checked_keywords(function):
    """Decorates a function or __init__ without **kwargs so that a misspelt keyword argument
    raises unknown_keyword's TypeError instead of Python's bare one."""
    import functools
    import inspect
    signature = inspect.signature(function)
    names = keyword_names(function)
    where = function.__qualname__.replace(".__init__", "")

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        for key in kwargs:
            if key not in signature.parameters:
                raise unknown_keyword(where, key, names)
        return function(*args, **kwargs)
    return wrapper


def _is_real(value) -> bool:
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, np.ndarray):
        return value.ndim == 0 and value.dtype.kind in "iuf"
    return isinstance(value, (numbers.Real, np.floating, np.integer))


def number(name: str, value, allowed: str = "") -> float:
    """A finite real number (not a bool, not a string); `allowed` is quoted in errors."""
    what = f"a finite number{' ' + allowed if allowed else ''}"
    if not _is_real(value):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be {what}, got {value!r}")
    return v


def positive(name: str, value, *, allow_zero: bool = False) -> float:
    bound = ">= 0" if allow_zero else "> 0"
    v = number(name, value, bound)
    if not (v >= 0.0 if allow_zero else v > 0.0):
        raise ValueError(f"{name} must be finite and {bound}, got {value!r}")
    return v


def in_range(name: str, value, lo: float, hi: float, *, lo_open=False, hi_open=False) -> float:
    lb = "(" if lo_open else "["
    rb = ")" if hi_open else "]"
    if not _is_real(value) or not math.isfinite(float(value)):
        raise ValueError(f"{name} must be a number in {lb}{lo}, {hi}{rb}, got {value!r}")
    v = float(value)
    below = v <= lo if lo_open else v < lo
    above = v >= hi if hi_open else v > hi
    if below or above:
        raise ValueError(f"{name} must be in {lb}{lo}, {hi}{rb}, got {value!r}")
    return v


def integer(name: str, value, lo: int | None = None, hi: int | None = None) -> int:
    """A whole number (an int, or a float with no fraction) in [lo, hi]; never truncated."""
    rng = (f" >= {lo}" if hi is None else f" in [{lo}, {hi}]") if lo is not None else \
        (f" <= {hi}" if hi is not None else "")
    if isinstance(value, (bool, np.bool_)) or not _is_real(value):
        raise ValueError(f"{name} must be a whole number{rng}, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v != math.floor(v):
        raise ValueError(f"{name} must be a whole number{rng}, got {value!r}")
    k = int(value)
    if (lo is not None and k < lo) or (hi is not None and k > hi):
        raise ValueError(f"{name} must be{rng}, got {value!r}")
    return k


def boolean(name: str, value) -> bool:
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise ValueError(f"{name} must be True or False, got {value!r}")


def choice(name: str, value, choices) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def vector(name: str, value, dim: int) -> np.ndarray:
    """`dim` finite numbers (one per axis)."""
    want = f"{name} must be {dim} finite numbers (one per axis of the {dim}D simulation)"
    if isinstance(value, (str, bytes)) or value is None:
        raise ValueError(f"{want}, got {value!r}")
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"{want}, got {value!r}") from None
    if len(items) != dim or not all(_is_real(v) for v in items):
        raise ValueError(f"{want}, got {value!r}")
    a = np.array([float(v) for v in items])
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{want}, got {value!r}")
    return a


def cpu_count() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def threads(name: str, value) -> int:
    """A thread count: a whole number >= 1; more than the machine's cores is capped to
    them with a warning (oversubscribed OpenMP threads spin and run many times slower)."""
    n = integer(name, value, lo=1)
    cores = cpu_count()
    if n > cores:
        warn(f"{name}={value!r} is more than the {cores} cores this process may use; "
             f"using {cores} (extra OpenMP threads only wait for each other)", stacklevel=4)
        n = cores
    return n


def points(name: str, value, dim: int | None = None) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers of shape (n, "
                         f"{dim if dim is not None else 'd'}), got {value!r:.80}") from None
    if a.ndim != 2 or a.shape[1] not in (2, 3) or (dim is not None and a.shape[1] != dim):
        want = f"(n, {dim})" if dim is not None else "(n, 2) or (n, 3)"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = np.flatnonzero(~np.all(np.isfinite(a), axis=1))
        raise ValueError(f"{name} has non-finite coordinates at rows {bad[:10].tolist()}: "
                         f"{a[bad[0]].tolist()}")
    return np.ascontiguousarray(a)


def volumes(name: str, value, n: int) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers > 0, got {value!r:.80}") from None
    if v.ndim == 0:
        v = np.full(n, float(v))
    if v.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {v.shape}")
    bad = np.flatnonzero(~(np.isfinite(v) & (v > 0.0)))
    if bad.size:
        raise ValueError(f"{name} must be finite and > 0; bad entries at {bad[:10].tolist()} "
                         f"(e.g. {v[bad[0]]!r})")
    return np.ascontiguousarray(v)


# ----------------------------------------------------------------------------- machine
def available_memory() -> int | None:
    """Bytes this process can still allocate: the smallest of the memory the kernel
    reports available (MemAvailable), the cgroup's limit minus its use, and the address
    space limit (RLIMIT_AS); None when nothing is known."""
    found = []
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
                    break
    except (OSError, ValueError, IndexError):
        pass
    for limit, usage in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                         ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                          "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            with open(limit) as f:
                text = f.read().strip()
            if text != "max" and int(text) < 1 << 60:
                with open(usage) as f:
                    found.append(max(0, int(text) - int(f.read().strip())))
                break
        except (OSError, ValueError):
            continue
    try:
        import resource
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm") as f:
                used = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            found.append(max(0, soft - used))
    except (ImportError, OSError, ValueError):
        pass
    if not found:
        try:
            found.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            return None
    return min(found)


def gigabytes(b: float) -> str:
    return f"{b / 1e9:.3g} GB" if b >= 1e9 else f"{b / 1e6:.3g} MB"
