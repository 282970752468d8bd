"""Running a scene script in a sandbox.

Scene scripts are untrusted. They run in a fresh Lua 5.4 state (lupa) in an environment
holding only: the base functions that cannot reach outside (no loadfile, no bytecode),
math, string (without dump), table, utf8, coroutine, a read-only os.clock/time/date,
print (to stderr), require/dofile of Lua files in the scene's own folder, a read-only
io.open/io.lines, and `gr`. What files a script may read is raytracer/access.py's policy.
They get no other io, os.execute, package.loadlib or debug, and no Python objects: lupa's
`python` module is removed, attribute access on Python objects is refused, and the gr
functions hand Lua nothing but numbers, strings and plain tables.
"""
from __future__ import annotations

import re
import threading
from importlib import resources
from pathlib import Path

import lupa.lua54 as lupa

from raytracer import _core
from raytracer.access import Access, default, inside, real
from raytracer.access import token as short_token
from raytracer.errors import RtError, SceneError
from raytracer.lua.dagview import CODEC, LuaDag
from raytracer.lua.gr import GrBindings
from raytracer.lua.interrupts import Interrupts
from raytracer.lua.older import read_file
from raytracer.lua.values import describe, did_you_mean
from raytracer.scene.assets import AssetCache
from raytracer.scene.job import RenderJob
from raytracer.scene.nodes import KIND_CODES, Where

LUA_MEMORY_LIMIT = 4 << 30          # bytes of Lua heap a script may use
_OUT_OF_MEMORY = f"the script ran out of memory (Lua may use at most {LUA_MEMORY_LIMIT >> 30} GiB)"
_LOCATED = re.compile(r"^(.*?):(\d+): (.*)$", re.S)
_CHUNK_NAME_MAX = 55   # Lua shortens longer chunk names ("...tail") in its messages
_NEAR = re.compile(r"( near ')(.*)'$", re.S)   # Lua's syntax errors end quoting the token they met
_MODULE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def _deny_attributes(obj, name, is_setting):
    raise AttributeError("scene scripts have no access to Python objects")


class ScriptRun:
    """One run of one scene script. `run()` returns its gr.render calls, in order."""

    def __init__(self, path: str | Path, *, bounds: bool = False, assets: AssetCache | None = None,
                 globals: dict | None = None, access: Access | None = None,
                 shutter: tuple[float, float] | None = None):
        self.path = Path(path)
        self.globals = dict(globals or {})   # extra script globals: the animation's frame, time, frames
        self.display = str(path)
        self.bounds = bounds
        self.shutter = shutter   # the render's shutter when it overrides the script's (lua/animate.py)
        self.assets = assets or AssetCache()
        self.scene_dir = self.path.parent
        self.access = default(access)
        self.reads = self.access.reads(self.path, self.assets.search_path)   # grows with each Lua file loaded
        self.chunks: dict[str, tuple[str, Path]] = {}   # token -> (display path, file)
        self.fatal: RtError | None = None
        self.internal: BaseException | None = None
        self.interrupted = False
        self.gr = GrBindings(self)

    # -- locations -----------------------------------------------------------------------
    def _token(self, display: str, file: Path) -> str:
        """The chunk name Lua shows for a file: its display path, or for a path too long for
        Lua to show whole, '...' and its tail from a '/' on (#N if even that is taken).
        Messages with these names are mapped back to the full path."""
        name = display
        if len(name) > _CHUNK_NAME_MAX:
            tail = display[-(_CHUNK_NAME_MAX - 3):]
            name = "..." + (tail[tail.index("/"):] if "/" in tail else tail)
        known = self.chunks.get(name)
        if known is not None and known[1] != file:
            name = f"#{len(self.chunks) + 1}"
        self.chunks[name] = (display, file)
        return name

    def where(self, source: str, line: int) -> Where:
        token = source[1:] if source.startswith("@") else source
        display = self.chunks.get(token, (token, None))[0]
        line = int(line or 0)
        return Where(display, abs(line), via_tail_call=line < 0)

    def dir_of(self, where: Where) -> Path:
        for display, file in self.chunks.values():
            if display == where.path:
                return file.parent
        return self.scene_dir

    def _located(self, message: str) -> SceneError:
        message = _NEAR.sub(lambda n: f"{n.group(1)}{short_token(n.group(2))}'", message)   # a long string or number
        m = _LOCATED.match(message)
        if m and m.group(1) in self.chunks:
            return SceneError(m.group(3), self.chunks[m.group(1)][0], int(m.group(2)))
        for token, (display, _) in self.chunks.items():
            message = message.replace(token + ":", display + ":")
        return SceneError(message, self.display, 0)

    # -- bridge ----------------------------------------------------------------------------
    def _wrap(self, fn):
        def call(source, line, *args):
            w = self.where(source, line)
            try:
                return fn(w, *args)
            except RtError as e:
                self.fatal = self.fatal or e
                raise
            except Exception as e:  # a bug in rt, not in the scene: keep it for the traceback
                self.internal = self.internal or e
                raise
        return call

    def _read_lua(self, where: Where, name, kind: str):
        """Source of a file for require/dofile: only Lua files inside the scene's folder."""
        if not isinstance(name, str):
            raise SceneError(f"{kind}: a file name string expected, got {describe(name)}", where.path, where.line)
        if kind == "require":
            if not _MODULE_NAME.match(name):
                raise SceneError(f"require: a module name like 'lib' or 'lib.shapes' expected, got '{name}'",
                                 where.path, where.line)
            if name.startswith("rt."):
                return self._rt_module(where, name)
            rel = Path(*name.split(".")).with_suffix(".lua")
        else:
            rel = Path(name)
        base = real(self.scene_dir)
        target = Path(real(Path(base) / rel))
        if rel.is_absolute() or not inside(str(target), [base]):
            raise SceneError(f"{kind}: only files inside the scene's folder can be loaded, got '{name}'",
                             where.path, where.line)
        self.reads.check(kind, name, target, where)
        if not target.is_file():
            raise SceneError(f"{kind}: file '{rel}' not found next to the scene ({self.scene_dir or '.'})",
                             where.path, where.line)
        text = target.read_text(encoding="utf-8", errors="replace")
        self.reads.add(target.parent)
        display = str(self.scene_dir / rel) if str(self.scene_dir) != "." else str(rel)
        return "@" + self._token(display, target), text

    def _rt_module(self, where: Where, name: str):
        """Source of one of the Lua modules rt ships (`require 'rt.terrain'`: lua/modules/)."""
        modules = resources.files("raytracer.lua").joinpath("modules")
        found = modules.joinpath(name[3:] + ".lua")
        if "." in name[3:] or not found.is_file():
            have = sorted("rt." + f.name[:-4] for f in modules.iterdir() if f.name.endswith(".lua"))
            raise SceneError(f"require: rt has no module '{name}' (it has {', '.join(have)})", where.path, where.line)
        return "@" + self._token(f"rt/{name[3:]}.lua", Path(str(found))), found.read_text(encoding="utf-8")

    def _tick(self) -> bool:
        """Called by a coroutine's count hook: Python runs pending signal handlers here,
        and the hook raises when the script was interrupted."""
        return self.interrupted

    def _on_sigint(self, signum, frame):
        # While the script runs, lua/interrupts.py's watcher stops the Lua side; Python code
        # the script called returns to it and fails there. Raised once the script is out.
        self.interrupted = True

    # -- running ---------------------------------------------------------------------------
    def _runtime(self):
        lua = lupa.LuaRuntime(register_eval=False, register_builtins=False, unpack_returned_tuples=True,
                              attribute_filter=_deny_attributes, max_memory=LUA_MEMORY_LIMIT, encoding=CODEC)
        # The DAG's store (ext/bindings/lua_store.cpp): its C functions go into this state,
        # handed to dag.lua through the bridge and taken out of the globals at once.
        store = _core.LuaStore(KIND_CODES["mesh"], KIND_CODES["csg"], LUA_MEMORY_LIMIT)
        store.install(int(lua.eval("string.format('%p', coroutine.running())"), 16), lupa.__file__, "_RT_STORE")
        bridge = {name: self._wrap(fn) for name, fn in self.gr.bridge().items()}
        bridge["store"] = lua.globals()._RT_STORE
        lua.execute("_RT_STORE = nil")
        bridge["read_lua"] = self._wrap(self._read_lua)
        bridge["read_file"] = self._wrap(lambda w, *args: read_file(self, w, *args))
        for name in ("older", "dag"):
            bridge[name + "_lua"] = resources.files("raytracer.lua").joinpath(name + ".lua").read_text(encoding="utf-8")
        bridge["kind_codes"] = lua.table_from(KIND_CODES)
        bridge["print"] = self.gr.print
        bridge["tick"] = self._tick
        bridge["suggest"] = lambda name, candidates: did_you_mean(name, candidates.split())
        prelude = resources.files("raytracer.lua").joinpath("prelude.lua").read_text(encoding="utf-8")
        api = lua.execute(prelude, lua.table_from(bridge))
        self.lua = lua   # lua/hints.py reads the frame of a gr call that got nil
        self.gr.dag = LuaDag(self, store, self.gr.objects, self.gr.surfaces, self.gr.material_wheres)
        lua.execute("python = nil; package.loaded.python = nil")
        return lua, api

    def run(self) -> list[RenderJob]:
        try:
            text = self.path.read_text(encoding="utf-8", errors="replace")
        except OSError as e:
            raise RtError(f"cannot read scene file: {e.strerror}", self.display) from None
        if text.startswith("\x1bLua"):
            raise RtError("precompiled Lua bytecode is not accepted; give the scene's source", self.display, 1)
        lua, api = self._runtime()
        env = api.make_env()
        for name, value in self.globals.items():
            env[name] = value
        chunk = self._token(self.display, self.path)
        loaded = lua.globals().load(text, "@" + chunk, "t", env)
        if isinstance(loaded, tuple):  # (nil, message): a syntax error
            raise self._located(str(loaded[1]))
        fn = loaded
        main_thread = threading.current_thread() is threading.main_thread()
        watcher = Interrupts(self, api.state(), lupa.__file__) if main_thread else None   # lupa: lupa.lua54
        try:
            result = api.run(fn)
        except lupa.LuaMemoryError:
            raise SceneError(_OUT_OF_MEMORY, self.display, 0) from None
        except lupa.LuaError:
            if not self.interrupted:   # the interrupt hook fires in rt's own frames too
                raise
            result = None
        finally:
            if watcher is not None:
                watcher.close()
        if self.interrupted:
            raise KeyboardInterrupt
        if self.internal is not None:
            raise self.internal
        if self.fatal is not None:
            raise self.fatal
        if isinstance(result, tuple) and result[0] is False:
            err = self._located(str(result[1]))
            if err.message.endswith("not enough memory"):
                err = SceneError(_OUT_OF_MEMORY, err.path, err.line)
            raise err
        if not self.gr.renders:
            lines = text.count("\n") + (0 if text.endswith("\n") else 1)
            raise SceneError("expected a gr.render call, but the script ended without one: nothing to render",
                             self.display, max(lines, 1))
        return self.gr.renders


    def release(self) -> None:
        """Drops every reference to the Lua state (lupa closes it with the last one)."""
        self.lua = None
        self.gr.dag = None
        self.gr.hints = None
        # A CSG solid's data holds its operands, which hold the DAG: a cycle through the Lua
        # state that Python's collector cannot see. What rendering needs is in the jobs.
        self.gr.objects.clear()


def run_scene(path: str | Path, **kwargs) -> list[RenderJob]:
    return ScriptRun(path, **kwargs).run()
