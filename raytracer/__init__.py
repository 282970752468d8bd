"""rt: an offline recursive ray tracer driven by Lua scene scripts."""
__version__ = "0.1.0"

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


def __getattr__(name: str):
    """raytracer.render, raytracer.load, ...: the Python API (raytracer/api.py), imported
    on first use so that `import raytracer` stays light for the CLI's subcommands."""
    import importlib
    api = importlib.import_module("raytracer.api")
    if name in api.__all__:
        return getattr(api, name)
    raise AttributeError(f"module 'raytracer' has no attribute '{name}'")
