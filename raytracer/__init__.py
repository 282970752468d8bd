"""rt: an offline recursive ray tracer driven by Lua scene scripts."""
__version__ = "0.1.0"

import importlib
import os

# The core's threads are rt's parallelism. OpenBLAS's own (numpy's matrix products while a
# scene is flattened) spin-wait after each call and took a core's share from the render:
# one thread, unless the user asked for more, and only if numpy is not loaded yet.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

try:
    from raytracer import _core  # noqa: F401  (the compiled core; every render needs it)
except ImportError as e:  # pragma: no cover - only without a build
    raise ImportError(
        "rt's compiled core (raytracer._core) is missing: run ./install.sh in the rt checkout "
        "(it builds ext/ and installs rt)") from e


# The names raytracer/api.py offers here (its __all__; tests/test_import_graph.py holds the two
# equal). Listed, not asked of api.py: `from raytracer import options` asks this module for
# the attribute before it imports the submodule, and must not load the API on the way.
API = ("LoadedScene", "RenderJob", "RenderResult", "RenderSettings", "RtError", "load", "render")


def __getattr__(name: str):
    """raytracer.render, raytracer.load, ...: the Python API (raytracer/api.py), imported
    on first use so that `import raytracer` stays light for the CLI's subcommands."""
    if name in API:
        return getattr(importlib.import_module("raytracer.api"), name)
    raise AttributeError(f"module 'raytracer' has no attribute '{name}'")
