-- Flattening the DAG of lua/dag.lua for gr.render: every path from the root to a geometry
-- node becomes one instance. This part walks the graph (order, cycles, path counts, the
-- world matrix of every path into a node with children); scene/flatten.py composes each
-- instance's matrix from these in bulk, with numpy, the same arithmetic as dag.lua's mul.
--
-- The order is the one flatten.py has always used: nodes in topological order (the reverse
-- of a depth-first post-order, children in the order added), each geometry node's paths
-- in the order its parents reached it. The core numbers primitives in this order.
local D, max_instances = ...
local S = D.store
local KIND, WH, XF, XC, POSE, CH, CW, MARK, OPS = S.KIND, S.WH, S.XF, S.XC, S.POSE, S.CH, S.CW, S.MARK, S.OPS
local mul, get = D.mul, D.get
local spack, srep, tunpack = string.pack, string.rep, table.unpack
local MESH = -1   -- _core.ShapeKind.mesh: the lowest geometry code (dag.lua)

local epoch = 0
local STAMP = 4294967296   -- MARK[id] = epoch * STAMP + position in the post-order (0: on the DFS path)

-- Packs the numbers t[first .. last] with format item `item`, in chunks a C call can take.
local CHUNK = 4096
local formats = {}
local function pack(t, first, last, item, out)
  out = out or {}
  local i = first
  while i <= last do
    local j = i + CHUNK - 1
    if j > last then j = last end
    local n = j - i + 1
    local key = item .. n
    local f = formats[key]
    if not f then f = '<' .. srep(item, n); formats[key] = f end
    out[#out + 1] = spack(f, tunpack(t, i, j))
    i = j + 1
  end
  return out
end
-- t[1 .. n] packed as one string Python reads as bytes: a first byte 255, never valid
-- UTF-8, makes the bridge's text codec hand it over whole (lua/runtime.py, BINARY).
function D.binary(t, n, item)
  local out = pack(t, 1, n, item, { '\255' })
  return table.concat(out)
end

-- Nodes reachable from root in post-order (order[1] finishes first). A cycle returns
-- ('cycle', where of the add_child that closed it, the ids from the repeated node on).
local function post_order(root)
  epoch = epoch + 1
  local on, base = epoch * STAMP, epoch * STAMP
  local order, no = {}, 0
  local sn, si, sa, top = { root }, { 0 }, { false }, 1
  local path, np = {}, 0
  while top > 0 do
    local id, i, at = sn[top], si[top], sa[top]
    top = top - 1
    local fresh = true
    if i == 0 then
      local m = MARK[id]
      if m > base then
        fresh = false   -- finished already: reached again through another parent
      elseif m == on then
        local ids, from = {}, np
        while path[from] ~= id do from = from - 1 end
        for k = from, np do ids[#ids + 1] = path[k] end
        return nil, at or WH[id], ids
      else
        MARK[id] = on
        np = np + 1
        path[np] = id
      end
    end
    if fresh then
      local list = CH[id]
      if list and i < #list then
        top = top + 1
        sn[top], si[top], sa[top] = id, i + 1, at
        top = top + 1
        sn[top], si[top], sa[top] = list[i + 1], 0, CW[id][i + 1]
      else
        path[np] = nil
        np = np - 1
        no = no + 1
        order[no] = id
        MARK[id] = base + no
      end
    end
  end
  return order, no
end

-- Every CSG solid's operands, and all below them, are reached too (lua/gr.py's warning
-- about geometry no render draws): MARK 1 is "reached", below any epoch's stamps.
local function reach_operands(order, no)
  local stack, top = {}, 0
  for k = 1, no do
    local ops = OPS[order[k]]
    if ops then
      top = top + 2
      stack[top - 1], stack[top] = ops[1], ops[2]
    end
  end
  local seen = {}
  while top > 0 do
    local id = stack[top]
    top = top - 1
    if not seen[id] then
    seen[id] = true
    if MARK[id] == 0 then MARK[id] = 1 end
    local list = CH[id]
    if list then for j = 1, #list do top = top + 1; stack[top] = list[j] end end
    local ops = OPS[id]
    if ops then top = top + 2; stack[top - 1], stack[top] = ops[1], ops[2] end
    end
  end
end

-- flatten(root, sink) -> 'ok', leaf count, packed path matrices | 'cycle', where, ids |
-- 'instances'. sink(node ids, open refs, close refs) gets the leaves in chunks (int32):
-- the node, the matrix of the path into it (0: identity, else a block of the returned
-- path matrices, 1-based) and at shutter close (-1: the path does not move).
local walk
function D.flatten(root, sink)
  -- The collector stays off while the walk runs: what it allocates lives until it returns,
  -- and a collection started now would trace the whole store for nothing.
  local running = collectgarbage('isrunning')
  collectgarbage('stop')
  local r = table.pack(pcall(walk, root, sink))
  if running then collectgarbage('restart') end
  if not r[1] then error(r[2], 0) end
  return table.unpack(r, 2, r.n)
end
function walk(root, sink)
  local order, no, ids = post_order(root)
  if not order then return 'cycle', no, ids end
  reach_operands(order, no)

  -- Paths into each node, counted first: refuse a scene that expands too far before
  -- anything is allocated. Indexed by post-order position.
  local count = { [no] = 1 }
  local total = 0
  for k = no, 1, -1 do
    local id = order[k]
    local c = count[k] or 0
    if KIND[id] >= MESH then
      total = total + c
      if total > max_instances then return 'instances' end
    end
    local list = CH[id]
    if list then
      for j = 1, #list do
        local p = MARK[list[j]] % STAMP
        count[p] = (count[p] or 0) + c
      end
    end
  end

  -- The matrices of the paths into each node (refs into W; one number for a single path).
  local W, nw = {}, 0
  local function store(m)
    nw = nw + 1
    local o = (nw - 1) * 12
    for i = 1, 12 do W[o + i] = m[i] end
    return nw
  end
  local function path_matrix(ref) if ref == 0 then return get(0) end
    local o = (ref - 1) * 12
    return { tunpack(W, o + 1, o + 12) }
  end
  local inc, incc = { [no] = 0 }, {}   -- position -> ref or list of refs; close refs (-1 static)
  local leaf_n, leaf_o, leaf_c, nl = {}, {}, {}, 0
  local function flush()
    if nl > 0 then
      sink(D.binary(leaf_n, nl, 'i4'), D.binary(leaf_o, nl, 'i4'), D.binary(leaf_c, nl, 'i4'), nl)
      nl = 0
    end
  end
  local function append(pos, o, c)
    local cur = inc[pos]
    if cur == nil then
      inc[pos] = o
      if c ~= -1 then incc[pos] = c end
      return
    end
    if type(cur) ~= 'table' then
      cur = { cur }
      inc[pos] = cur
      incc[pos] = { incc[pos] or -1 }
    end
    cur[#cur + 1] = o
    local cc = incc[pos]
    cc[#cc + 1] = c
  end

  -- The refs of what one path into node id gives its children (the close ref -1: static).
  local function child_refs(id, o, c, moving)
    local own = XF[id]
    local pose = POSE[id]
    local co = o
    if pose or own ~= 0 then
      local here = pose and mul(get(pose), get(own)) or get(own)
      co = store(o == 0 and here or mul(path_matrix(o), here))
    end
    if not moving then return co, -1 end
    local pc = c ~= -1 and c or o
    local xc = XC[id]
    if xc then
      local here_close = pose and mul(get(pose), get(xc)) or get(xc)
      return co, store(pc == 0 and here_close or mul(path_matrix(pc), here_close))
    end
    if pose or own ~= 0 then
      local here = pose and mul(get(pose), get(own)) or get(own)
      return co, store(pc == 0 and here or mul(path_matrix(pc), here))
    end
    return co, pc
  end
  local function leaf(id, o, c, moving)
    nl = nl + 1
    leaf_n[nl], leaf_o[nl] = id, o
    leaf_c[nl] = moving and (c ~= -1 and c or o) or -1
    if nl == CHUNK then flush() end
  end

  for k = no, 1, -1 do
    local id = order[k]
    local opens, closes = inc[k], incc[k]
    inc[k], incc[k] = nil, nil
    local geometry, list = KIND[id] >= MESH, CH[id]
    if type(opens) ~= 'table' then   -- one path: the common case, with no table made
      local c = closes or -1
      local moving = c ~= -1 or XC[id] ~= nil
      if geometry then leaf(id, opens, c, moving) end
      if list then
        local co, cc = child_refs(id, opens, c, moving)
        for j = 1, #list do append(MARK[list[j]] % STAMP, co, cc) end
      end
    else
      local moving = XC[id] ~= nil
      for j = 1, #opens do if closes[j] ~= -1 then moving = true end end
      if geometry then for j = 1, #opens do leaf(id, opens[j], closes[j], moving) end end
      if list then
        local child_o, child_c = {}, {}
        for j = 1, #opens do child_o[j], child_c[j] = child_refs(id, opens[j], closes[j], moving) end
        for c = 1, #list do
          local pos = MARK[list[c]] % STAMP
          for j = 1, #opens do append(pos, child_o[j], child_c[j]) end
        end
      end
    end
  end
  flush()
  return 'ok', total, D.binary(W, nw * 12, 'd')
end

-- The geometry nodes no render reached, but CSG operands (part of their solid): how many,
-- and the first made.
function D.unreached()
  local operand = S.OPERAND
  local n, first = 0, nil
  for id = 1, (D.count()) do
    if KIND[id] >= MESH and MARK[id] == 0 and not operand[id] then
      n = n + 1
      first = first or id
    end
  end
  return n, first
end
