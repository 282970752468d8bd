-- The older course API (gr-api.md, "The older course API"): gr.mesh with inline tables and
-- a read-only io.open/io.lines. Loaded by prelude.lua in the unrestricted state; it gets
-- prelude's `where` and `call` and returns the pieces make_env and gr.mesh use. Scene code
-- sees only the closures made here, never `py`.
local py, where, call = ...
local type, select, error, pairs, tostring = type, select, error, pairs, tostring
local mtype, tointeger = math.type, math.tointeger
local sformat, ssub, sfind, smatch, tconcat = string.format, string.sub, string.find, string.match, table.concat
local FLT_MAX = 3.4028234663852886e38

-- A Lua list (keys exactly 1..#t) or nil and the first key that is not in it.
local function list_length(t)
  local n = #t
  for k in pairs(t) do
    if mtype(k) ~= 'integer' or k < 1 or k > n then
      return nil, type(k) == 'string' and "'" .. k .. "'" or tostring(k)
    end
  end
  return n
end

-- The vertices and faces of gr.mesh(name, vertices, faces) as text the Python side reads
-- in bulk: "x y z x y z ..." and the fan-triangulated faces "a b c a b c ...", 0-based.
-- (Lua strings cross to Python as UTF-8 text, so binary string.pack output cannot.)
-- Reading the tables element by element from Python would cost about a microsecond a number.
-- On a problem: nil, nil, where in the arguments, what was expected, the value given (and
-- a description of it when the value alone does not say what is wrong).
local function pack_mesh(verts, faces)
  if type(verts) ~= 'table' then return nil, nil, 'argument 2 (vertices)', 'a list of {x, y, z}', verts end
  local nv, key = list_length(verts)
  if not nv then return nil, nil, 'argument 2 (vertices)', 'a list of {x, y, z}', nil, 'a table with the key ' .. key end
  if nv == 0 then return nil, nil, 'argument 2 (vertices)', 'a list of {x, y, z}', verts end
  local vparts = {}
  for i = 1, nv do
    local v = verts[i]
    local at = 'argument 2 (vertices)[' .. i .. ']'
    if type(v) ~= 'table' or list_length(v) ~= 3 then return nil, nil, at, '3-tuple {x, y, z}', v end
    for c = 1, 3 do
      local x = v[c]
      if type(x) ~= 'number' then return nil, nil, at .. '[' .. c .. ']', 'number', x end
      if not (x >= -FLT_MAX and x <= FLT_MAX) then
        return nil, nil, at .. '[' .. c .. ']', 'finite number within single-precision range', x
      end
    end
    vparts[i] = sformat('%.17g %.17g %.17g', v[1], v[2], v[3])
  end
  if type(faces) ~= 'table' then
    return nil, nil, 'argument 3 (faces)', 'a list of faces (lists of 0-based vertex indices)', faces
  end
  local nf
  nf, key = list_length(faces)
  if not nf then
    return nil, nil, 'argument 3 (faces)', 'a list of faces (lists of 0-based vertex indices)', nil,
      'a table with the key ' .. key
  end
  if nf == 0 then return nil, nil, 'argument 3 (faces)', 'a list of faces (lists of 0-based vertex indices)', faces end
  local tparts, nt = {}, 0
  local idx = {}
  for i = 1, nf do
    local f = faces[i]
    local at = 'argument 3 (faces)[' .. i .. ']'
    local k = type(f) == 'table' and list_length(f)
    if not k or k < 3 then return nil, nil, at, 'a list of at least 3 vertex indices', f end
    for c = 1, k do
      local x = f[c]
      local j = type(x) == 'number' and tointeger(x)
      if not j then return nil, nil, at .. '[' .. c .. ']', 'a whole number (a 0-based vertex index)', x end
      if j < 0 or j >= nv then
        return nil, nil, at .. '[' .. c .. ']',
          sformat('a vertex index from 0 to %d (0-based: the mesh has %d vertices)', nv - 1, nv), x
      end
      idx[c] = j
    end
    for c = 2, k - 1 do  -- a fan from the first corner, as OBJ polygons are cut
      nt = nt + 1
      tparts[nt] = sformat('%d %d %d', idx[1], idx[c], idx[c + 1])
    end
  end
  return tconcat(vparts, ' '), tconcat(tparts, ' ')
end

-- The Lua 5.4 read formats, with or without the older '*' ('*a', '*l', '*n').
local function read_one(h, fmt)
  local s, pos = h.text, h.pos
  if mtype(fmt) == 'integer' or (type(fmt) == 'number' and tointeger(fmt)) then
    local n = tointeger(fmt)
    if pos > #s then return nil end  -- at the end even read(0) fails, as in Lua
    if n <= 0 then return '' end
    h.pos = pos + n
    return ssub(s, pos, pos + n - 1)
  end
  if type(fmt) ~= 'string' then return nil, "bad argument to 'read' (invalid format)" end
  local f = ssub(fmt, 1, 1) == '*' and ssub(fmt, 2, 2) or ssub(fmt, 1, 1)
  if f == 'a' then
    h.pos = #s + 1
    return ssub(s, pos)
  elseif f == 'l' or f == 'L' then
    if pos > #s then return nil end
    local e = sfind(s, '\n', pos, true)
    if not e then
      h.pos = #s + 1
      return ssub(s, pos)
    end
    h.pos = e + 1
    return ssub(s, pos, f == 'l' and e - 1 or e)
  elseif f == 'n' then
    local b = sfind(s, '%S', pos) or #s + 1
    local num = smatch(s, '^[%+%-]?0[xX][%x%.]+[pP]?[%+%-]?%d*', b) or smatch(s, '^[%+%-]?%d*%.?%d*[eE][%+%-]?%d+', b)
      or smatch(s, '^[%+%-]?%d*%.?%d*', b)
    local v = tonumber(num)
    h.pos = b + #num
    return v
  end
  return nil, "bad argument to 'read' (invalid format '" .. tostring(fmt) .. "')"
end

local function read(h, n, ...)
  if n == 0 then return read_one(h, 'l') end
  local out = {}
  for i = 1, n do
    local v, err = read_one(h, (select(i, ...)))
    if err then error(err, 3) end
    out[i] = v
    if v == nil then return table.unpack(out, 1, i) end
  end
  return table.unpack(out, 1, n)
end

-- A read-only file handle over the file's bytes (read whole by Python, at open).
local File = {}
local file_mt = { __index = File, __metatable = 'file',
  __name = 'FILE*' }
local handles = setmetatable({}, { __mode = 'k' })
file_mt.__tostring = function(h)
  local st = handles[h]
  return st.closed and 'file (closed)' or 'file (' .. st.name .. ')'
end

local function check(h, method)
  local st = handles[h]
  if not st then error("bad argument #1 to '" .. method .. "' (file expected; call it as f:" .. method .. "(...), with a colon)", 3) end
  if st.closed then error('attempt to use a closed file', 3) end
  return st
end
function File.read(h, ...)
  return read(check(h, 'read'), select('#', ...), ...)
end
function File.lines(h, ...)
  local st, n, fmts = check(h, 'lines'), select('#', ...), table.pack(...)
  return function()
    if st.closed then error('file is already closed', 2) end
    return read(st, n, table.unpack(fmts, 1, n))
  end
end
function File.close(h)
  local st = check(h, 'close')
  st.closed = true
  st.text = ''
  return true
end
file_mt.__index = function(_, k)
  local m = File[k]
  if m == nil then
    error("a file opened by io.open has no method '" .. tostring(k) .. "' (read-only files: read, lines, close)", 2)
  end
  return m
end

local function open(src, line, fn, path, mode)
  local text, message = call(py.read_file, src, line, fn, path, mode)
  if text == nil then return nil, message, 2 end
  local h = setmetatable({}, file_mt)
  handles[h] = { text = text, pos = 1, name = path, closed = false }
  return h
end

-- The scene's io: open and lines, reading only.
local function make_io()
  local io = {}
  function io.open(path, mode)
    local src, line = where()
    return open(src, line, 'io.open', path, mode)
  end
  function io.lines(path, ...)
    local src, line = where()
    local h, message = open(src, line, 'io.lines', path, nil)
    if not h then error(message, 2) end
    local st, n, fmts = handles[h], select('#', ...), table.pack(...)
    return function()
      if st.closed then return nil end
      local r = table.pack(read(st, n, table.unpack(fmts, 1, n)))
      if r[1] == nil then File.close(h) end
      return table.unpack(r, 1, r.n)
    end
  end
  -- Anything else of io fails with a message that says what there is.
  return setmetatable(io, { __metatable = 'io', __index = function(_, k)
    error('io.' .. tostring(k) .. ' is not available: scene scripts can only read files, with io.open and io.lines', 2)
  end })
end

return { pack_mesh = pack_mesh, make_io = make_io }
