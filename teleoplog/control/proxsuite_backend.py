"""proxsuite, in its portable build: bit-reproducible solves.

The ``proxsuite`` package loads its AVX-512 or AVX2 build when the CPU has the
instructions. Those builds give results that differ in the last bits from one QP object
to the next (with the alignment of their internal buffers), so two runs of the same
replay would not be byte-identical. The portable build is reproducible and as fast on
the controller's 38-variable QP. Importing this module first makes ``import proxsuite``
(ours, and any later one in the process, e.g. qpsolvers') resolve to the portable build.
If proxsuite was imported before, that build is kept (two builds cannot share a
process) and :data:`REPRODUCIBLE` says whether it is the portable one.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types

PORTABLE_BUILD = "proxsuite_pywrap"


def _load() -> types.ModuleType:
    existing = sys.modules.get("proxsuite")
    if existing is not None:
        return existing
    spec = importlib.util.find_spec("proxsuite")
    if spec is None or spec.submodule_search_locations is None:
        raise ImportError("proxsuite is not installed")
    package = types.ModuleType("proxsuite", "proxsuite, portable build (see teleoplog)")
    package.__path__ = list(spec.submodule_search_locations)
    sys.modules["proxsuite"] = package
    try:
        build = importlib.import_module(f"proxsuite.{PORTABLE_BUILD}")
    except ImportError:
        del sys.modules["proxsuite"]
        return importlib.import_module("proxsuite")
    package._submodule = build  # as proxsuite's own __init__ names it
    package.__getattr__ = lambda name: getattr(build, name)  # PEP 562 forwarding
    package.__dir__ = lambda: dir(build)
    return package


proxsuite = _load()
_build = getattr(proxsuite, "_submodule", None)
REPRODUCIBLE: bool = _build is not None and _build.__name__.endswith(f".{PORTABLE_BUILD}")
"""True when the solver in use is the portable, bit-reproducible build."""
