"""rt: an offline recursive ray tracer driven by Lua scene scripts."""
__version__ = "0.1.0"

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
