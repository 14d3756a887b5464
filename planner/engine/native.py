"""The engine's compiled library: built once per machine from ``src/*.cpp`` with the system's C++ compiler, cached, loaded.

The library has no dependency but the C++ standard library and is called through :mod:`ctypes`, so it
does not depend on the Python version. It is built the first time an engine is made (seconds) and cached
under a name that carries a digest of its sources and flags, beside this module (``__pycache__``) or,
where that is not writable, in ``$XDG_CACHE_HOME/whole-arm-rearrangement``. Builds write to a temporary
file and rename it into place, so processes building at once do not corrupt it.

The compiler is ``$CXX``, else ``c++``, ``g++`` or ``clang++`` from ``PATH``. ``-ffp-contract=off`` keeps
the compiler from fusing multiplies and adds, which would change results in the last bits from one CPU to
another; nothing like ``-ffast-math`` is used.
"""

from __future__ import annotations

import ctypes
import hashlib
import logging
import os
import platform
import shutil
import subprocess
import sys
import tempfile
from functools import lru_cache
from pathlib import Path

__all__ = ["library", "NativeUnavailable", "ModelIn", "GoalIn", "PropagationIn", "SOURCE_DIR", "build_command"]

SOURCE_DIR = Path(__file__).resolve().parent / "src"
FLAGS = ("-O2", "-std=c++17", "-ffp-contract=off", "-fPIC", "-shared")
ABI_VERSION = 11


class NativeUnavailable(RuntimeError):
    """The compiled library cannot be built or loaded here (no C++ compiler, a failed build); the message says why."""


_P = ctypes.c_void_p
_I = ctypes.c_int64
_D = ctypes.c_double


class ModelIn(ctypes.Structure):
    """``engine.cpp``'s ``ModelIn``: the model's arrays (pointers) and numbers, in its field order."""

    _fields_ = [(n, _I) for n in ("nj", "nq", "G", "M", "S", "P", "L", "nverts", "fpmax")] + [
        ("jR", _P), ("jp", _P), ("jkind", _P), ("parent", _P), ("qidx", _P), ("jaxis", _P), ("lower", _P), ("upper", _P),
        ("ee_joint", _I), ("ee_R", _P), ("ee_p", _P),
        ("skind", _P), ("ssize", _P), ("sv0", _P), ("sv1", _P), ("verts", _P),
        ("gjoint", _P), ("glink", _P), ("gR", _P), ("gp", _P), ("gradius", _P),
        ("ljoint", _P), ("lR", _P), ("lp", _P), ("self_pairs", _P),
        ("obj_offset", _P), ("obj_box_centre", _P), ("obj_half", _P), ("obj_com", _P), ("cop", _P), ("adiag", _P),
        ("ls_c", _P), ("mu", _P), ("fp_radius", _P), ("fp_count", _P), ("fp_verts", _P), ("fp_edges", _P), ("fp_len", _P),
        ("fp_out", _P), ("stat_R", _P), ("stat_t", _P), ("stat_lo", _P), ("stat_hi", _P),
        ("table_z", _D), ("com_lo", _P), ("com_hi", _P), ("table_lo", _P), ("table_hi", _P), ("tol", _D), ("margin", _D), ("sin_max", _D),
        ("object_contact", _I), ("resting", _I), ("patch_mean", _I), ("corner_snap", _D),
        ("tipping", _I), ("judge_objects", _I), ("tip_table", _I), ("table_pos", _P), ("table_size", _P), ("mu_support", _P),
        ("tip_safety", _P), ("heights", _P), ("gbox_lo", _P), ("gbox_hi", _P), ("tfp_radius", _P), ("tfp_count", _P),
        ("tfp_verts", _P), ("tfp_edges", _P), ("tfp_len", _P), ("tfp_out", _P), ("portable_math", _I), ("coal_touch", _I), ("epa_repair", _I),
        ("support_load", _I), ("load_refinements", _I), ("ls_kmax", _I), ("ls_count", _P), ("ls_samples", _P),
    ]


class PropagationIn(ctypes.Structure):
    """``engine.cpp``'s ``PropagationIn``: the propagator's constants for one call."""

    _fields_ = [("dt", _D), ("plane_z", _D), ("up", _D * 3), ("rcond", _D), ("tolerance", _D), ("max_step", _P),
                ("speed_limited", _I)]


class GoalIn(ctypes.Structure):
    """``engine.cpp``'s ``GoalIn``: kind 0 none, 1 object ``index`` within ``radius`` of (x, y), 2 the arm near ``q_goal``."""

    _fields_ = [("kind", _I), ("index", _I), ("x", _D), ("y", _D), ("radius", _D), ("q_goal", _P)]


_SIGNATURES = {
    "engine_abi_version": (_I, []),
    "engine_new": (_P, [ctypes.POINTER(ModelIn)]),
    "engine_free": (None, [_P]),
    "engine_step": (_I, [_P, _P, _P, _P, _P, _P, _I, _P, _P, _P]),
    "engine_propagate": (_I, [_P, ctypes.POINTER(PropagationIn), _P, _P, _D, _D, _D, _P, _I, ctypes.POINTER(GoalIn), _P,
                              _P, _P, _I, _P, _P, _P, _P]),
    "engine_follow": (_I, [_P, _P, _I, _P, _P, _P, _I, _P, _I, _P, _P]),
    "engine_counters": (None, [_P, _P]),
    "engine_query": (_I, [_P, _P, _P, _I, _P, _P, _P, _P, _P, _P]),
    "engine_valid": (_I, [_P, _P, _P, _D, _P]),
    "engine_arm_valid": (_I, [_P, _P, _P]),
    "engine_project": (_I, [_P, ctypes.POINTER(PropagationIn), _P, _D, _D, _I]),
    "engine_planar": (_I, [_P, _P, _P, _P, _I, _P, _P, _P, _P, _P, _P, _P]),
    "engine_forward": (None, [_P, _P, _P, _P]),
    "engine_hand_jacobian": (None, [_P, _P, _P]),
    "engine_next_configuration": (_I, [_P, ctypes.POINTER(PropagationIn), _P, _D, _D, _D, _P, _P]),
    "portable_functions": (None, [_D, _P]),
    "geometry_pair": (None, [_I, _P, _P, _P, _P, _I, _I, _P, _P, _P, _P, _I, _D, _P]),
    "geometry_patch": (_I, [_I, _P, _P, _P, _P, _I, _I, _P, _P, _P, _P, _I, _P, _P, _D, _P]),
    "lcp_solve": (_I, [_P, _P, _I, _D, _P]),
    "quasistatic_solve": (_I, [_I, _P, _P, _P, _I, _P, _P, _P, _P, _P, _P, _P, _P]),
    "nn_new": (_P, [_I, _I, _D, _P, _D]),
    "nn_free": (None, [_P]),
    "nn_rebuild": (None, [_P]),
    "nn_add": (_I, [_P, _P, _P, _I]),
    "nn_nearest": (_I, [_P, _P, _P, _P]),
    "nn_distances": (None, [_P, _P, _P, _P]),
}


def _sources() -> list[Path]:
    return sorted(SOURCE_DIR.glob("*.[ch]pp"))


def _compiler() -> str:
    for candidate in (os.environ.get("CXX", "").split()[:1] or []) + ["c++", "g++", "clang++"]:
        path = shutil.which(candidate)
        if path:
            return path
    raise NativeUnavailable("the compiled engine needs a C++ compiler and none was found (set CXX, or install g++ or "
                            "clang++); physics.engine=reference runs without one")


def _digest(compiler: str) -> str:
    h = hashlib.sha256()
    for path in _sources():
        h.update(path.name.encode())
        h.update(path.read_bytes())
    h.update(" ".join(FLAGS).encode())
    h.update(f"{compiler}|{platform.machine()}|{sys.platform}".encode())
    return h.hexdigest()[:16]


def _cache_dirs() -> list[Path]:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return [Path(__file__).resolve().parent / "__pycache__", Path(base) / "whole-arm-rearrangement"]


def build_command(compiler: str, output: Path) -> list[str]:
    """The compiler's command line for the library (one translation unit: ``src/engine.cpp`` includes the rest)."""
    return [compiler, *FLAGS, "-o", str(output), str(SOURCE_DIR / "engine.cpp")]


BUILD_NOTICE = "building the compiled physics engine for this machine, once (about 10 s; cached in {folder})"
"""The one line logged (``planner.engine``, level WARNING: printed to stderr unless logging is configured) before the
library is built; the build happens before any search's clock starts."""


def _build(compiler: str, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    logging.getLogger("planner.engine").warning(BUILD_NOTICE.format(folder=target.parent))
    fd, tmp = tempfile.mkstemp(prefix=target.stem + ".", suffix=".tmp.so", dir=target.parent)
    os.close(fd)
    try:
        done = subprocess.run(build_command(compiler, Path(tmp)), capture_output=True, text=True)
        if done.returncode != 0:
            first = (done.stderr.strip().splitlines() or ["no output"])[0]
            raise NativeUnavailable(f"building the compiled engine with {compiler} failed: {first}")
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


@lru_cache(maxsize=None)
def library() -> ctypes.CDLL:
    """The compiled library, built first if this machine has none cached (see the module docstring).

    Raises:
        NativeUnavailable: no C++ compiler, or the build failed.
    """
    compiler = _compiler()
    name = f"engine-{_digest(compiler)}.so"
    for directory in _cache_dirs():
        if (directory / name).is_file():
            target = directory / name
            break
    else:
        target = None
        for directory in _cache_dirs():
            try:
                _build(compiler, directory / name)
                target = directory / name
                break
            except PermissionError:
                continue
            except OSError as exc:
                if not os.access(directory.parent if not directory.exists() else directory, os.W_OK):
                    continue
                raise NativeUnavailable(f"building the compiled engine failed: {exc}") from None
        if target is None:
            raise NativeUnavailable("no writable place to cache the compiled engine (tried "
                                    + ", ".join(str(d) for d in _cache_dirs()) + ")")
    lib = ctypes.CDLL(str(target))
    for fname, (restype, argtypes) in _SIGNATURES.items():
        fn = getattr(lib, fname)
        fn.restype = restype
        fn.argtypes = argtypes
    if lib.engine_abi_version() != ABI_VERSION:
        raise NativeUnavailable(f"the cached engine library {target} is of another version")
    return lib
