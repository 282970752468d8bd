"""rt: an offline recursive ray tracer driven by Lua scene scripts."""
__version__ = "0.1.0"
