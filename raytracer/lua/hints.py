"""What an error about a nil argument says about where the nil came from (issue 15, item 6).

`root:add_child(sl)` with `s1` meant gives child = nil. The scene's source at the line Lua
reports (lua/luasource.py) says which expression was the argument; when it is a plain name,
the Lua frame of that call (its locals and upvalues, and its _ENV for globals) says whether
it is a local holding nil or a global never set, and which names in scope are close:

    add_child: argument 1 (child): node expected, got nil (the global 'sl' is not defined; did you mean 's1'?)

Every step checks instead of guessing, and any doubt leaves the message as it was ("got
nil"): the call must be the only one of that function the source has at that line, the
frame above the gr function must be that line's (not a pcall, a coroutine or a load()ed
chunk), and the name must hold nil there. A call with a dot where the colon belongs
(`root.add_child(s)`: s became self) keeps its colon hint, now only when the source shows
the dot."""
from __future__ import annotations

import re

from raytracer.errors import SceneError
from raytracer.lua.luasource import call_site, tokens
from raytracer.lua.values import NilArgument

# Runs in the unrestricted Lua state, called from Python while a gr function runs. Levels:
# 1 this function, 2 the Python callback and 3 the pcall of prelude.lua's call() (C), 4 call()
# and 5 the gr function (the prelude's chunk, like this one), 6 the scene code.
_SCOPE_LUA = r"""
local getinfo, getlocal, getupvalue, getmetatable = debug.getinfo, debug.getlocal, debug.getupvalue, getmetatable
local rawget, next, type, ssub, tconcat = rawget, next, type, string.sub, table.concat
local function kind(v)
  local mt = getmetatable(v)
  if type(mt) == 'string' then return mt end   -- node, material, light, texture
  return type(v)
end
return function(source, line, name)
  local me = getinfo(1, 'S').source
  local a, b, c, d, e = getinfo(2, 'S'), getinfo(3, 'S'), getinfo(4, 'S'), getinfo(5, 'S'), getinfo(6, 'Slf')
  if not (a and b and c and d and e) then return nil end
  if a.what ~= 'C' or b.what ~= 'C' or c.source ~= me or d.source ~= me then return nil end
  if e.source ~= source or e.currentline ~= line then return nil end
  local vars = {}
  local i = 1
  while true do   -- outer locals the function uses; its own active locals shadow them
    local n, v = getupvalue(e.func, i)
    if n == nil then break end
    vars[n] = { v }
    i = i + 1
  end
  i = 1
  while true do
    local n, v = getlocal(6, i)
    if n == nil then break end
    if ssub(n, 1, 1) ~= '(' then vars[n] = { v } end
    i = i + 1
  end
  local env = vars._ENV and vars._ENV[1]
  local scope, isnil
  if vars[name] and name ~= '_ENV' then
    scope, isnil = 'local', vars[name][1] == nil
  elseif type(env) == 'table' then
    scope, isnil = 'global', rawget(env, name) == nil
  else
    return nil
  end
  local names = {}
  for n, var in next, vars do
    if n ~= '_ENV' and var[1] ~= nil then names[#names + 1] = n .. '=' .. kind(var[1]) end
  end
  if type(env) == 'table' then
    for k, v in next, env do
      if type(k) == 'string' and vars[k] == nil then names[#names + 1] = k .. '=' .. kind(v) end
    end
  end
  return scope, isnil, tconcat(names, ' ')
end
"""
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# Look-alike characters: 'sl' for 's1' is one slip, not a different name.
_CONFUSABLE = {frozenset(p) for p in ("l1", "I1", "Il", "O0", "o0")}


def _distance(a: str, b: str) -> float:
    """Edit distance with adjacent transpositions; swapping look-alikes costs 0.5."""
    prev2, prev = None, [float(j) for j in range(len(b) + 1)]
    for i, ca in enumerate(a, 1):
        row = [float(i)] + [0.0] * len(b)
        for j, cb in enumerate(b, 1):
            sub = 0.0 if ca == cb else 0.5 if frozenset((ca, cb)) in _CONFUSABLE else 1.0
            row[j] = min(prev[j] + 1, row[j - 1] + 1, prev[j - 1] + sub)
            if prev2 is not None and i > 1 and j > 1 and ca == b[j - 2] and a[i - 2] == cb:
                row[j] = min(row[j], prev2[j - 2] + 1)
        prev2, prev = prev, row
    return prev[-1]


def closest(name: str, candidates) -> str | None:
    """The candidate one slip away from `name` (two for names over 4 characters), if any."""
    limit = 1.0 if len(name) <= 4 else 2.0
    best = None
    for c in candidates:
        if c == name:
            continue
        d = 0.25 if c.lower() == name.lower() else _distance(name, c)
        if d <= limit and d < len(name) and (best is None or (d, c) < best):
            best = (d, c)
    return best[1] if best else None


class Hints:
    """The hints of one script run (runtime.ScriptRun: its chunks and its Lua state)."""

    def __init__(self, run):
        self.run = run
        self._scope = None
        self._tokens: dict[str, list | None] = {}

    def wrap(self, fn):
        """fn with its NilArgument errors completed by what the source says."""
        def call(w, *args):
            try:
                return fn(w, *args)
            except NilArgument as e:
                raise SceneError(e.message + self.hint(e), e.path, e.line) from None
        return call

    def hint(self, e: NilArgument) -> str:
        try:
            return self._hint(e)
        except Exception:   # a hint is a bonus: the error itself must always get out
            return ""

    def _source(self, path: str):
        for token, (display, file) in self.run.chunks.items():
            if display == path and file is not None:
                if token not in self._tokens:
                    self._tokens[token] = tokens(file.read_text(encoding="utf-8", errors="replace"))
                return token, self._tokens[token]
        return None, None

    def _hint(self, e: NilArgument) -> str:
        w = e.where
        if w.via_tail_call:
            return ""
        token, toks = self._source(w.path)
        if toks is None:
            return ""
        method = not e.fn.startswith("gr.")
        site = call_site(toks, w.line, e.fn if method else e.fn[3:], method)
        if site is None:
            return ""
        dot_method = method and site.style == "dot"
        index = e.position + (1 if dot_method else 0)   # n.m(x): x is self, the 1st argument is the 2nd
        if index > len(site.args):
            if not site.last_is_single():
                return ""
            if dot_method:
                return f" ({e.dot_hint or f'call it as n:{e.fn}(...), with a colon'})"
            n = len(site.args)
            return " (the call passes no arguments)" if n == 0 else \
                f" (the call passes only {n} argument{'s' if n > 1 else ''})"
        expr = site.args[index - 1]
        if len(expr) != 1 or expr[0].kind != "name":
            return ""   # an expression: no name to give
        name = expr[0].text
        found = self._scope_of("@" + token, w.line, name)
        if not found or not found[1]:
            return ""
        scope, _, names = found
        if scope == "local":
            return f" (the local '{name}' is nil)"
        fits = []
        for entry in names.split(" "):
            n, _, kind = entry.rpartition("=")
            if _IDENTIFIER.match(n) and (not e.expect or kind in e.expect):
                fits.append(n)
        close = closest(name, fits)
        return f" (the global '{name}' is not defined" + (f"; did you mean '{close}'?)" if close else ")")

    def _scope_of(self, source: str, line: int, name: str):
        lua = getattr(self.run, "lua", None)
        if lua is None:
            return None
        if self._scope is None:
            self._scope = lua.execute(_SCOPE_LUA)
        found = self._scope(source, line, name)
        return found if isinstance(found, tuple) and len(found) == 3 else None
