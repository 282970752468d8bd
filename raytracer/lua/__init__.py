"""The Lua binding: a sandboxed Lua 5.4 runtime (lupa) that runs scene scripts and the
`gr` table they call. See runtime.py for the sandbox and gr.py for the functions."""
from raytracer.lua.runtime import run_scene

__all__ = ["run_scene"]
