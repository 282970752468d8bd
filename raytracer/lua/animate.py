"""The gr calls of keyframe animation (gr-api.md section 4, "Animation"): n:keyframes and
gr.camera_path, a mixin of GrBindings (lua/gr.py). The curves are scene/keyframes.py's; the
motion blur of keyframed nodes (their transforms over the shutter) is
scene/keyframe_steps.py's."""

from __future__ import annotations

import math

from raytracer.lua.values import Args, describe, did_you_mean, is_table
from raytracer.scene.keyframe_steps import shutter_times
from raytracer.scene.keyframes import (
    INTERPOLATIONS,
    CameraPath,
    Keyframes,
    LinearChannel,
    PositionChannel,
    RotationChannel,
    Style,
    axis_angle,
    camera_frame,
)
from raytracer.scene.nodes import Where

ANIMATION_CALLS = ["keyframes", "camera_path"]
STYLE_FIELDS = {"interpolation": 0, "tension": 0, "continuity": 0, "bias": 0, "ease": 0, "constant_speed": 0}
KEY_FIELDS = {"time": 0, "translate": 0, "rotate": 0, "quat": 0, "scale": 0}
CAMERA_KEY_FIELDS = {"time": 0, "eye": 0, "view": 0, "up": 0}


def _key_list(a: Args, spec, what: str) -> tuple[list, dict]:
    """The keys (the table's list part) and its named fields (the style)."""
    if spec is None:
        raise a.nil(what, "a table of keys", ("table",))
    if not is_table(spec):
        raise a.fail(f"{what}: a table of keys expected, got {describe(spec)}")
    keys, named = [], {}
    for k in spec.keys():
        if isinstance(k, str):
            named[k] = spec[k]
        elif not (isinstance(k, int) and not isinstance(k, bool) and k >= 1):
            raise a.fail(f"{what}: keys in a list and named options expected, got the key {describe(k)}")
    n = sum(1 for k in spec.keys() if not isinstance(k, str))
    for i in range(1, n + 1):
        if spec[i] is None:
            raise a.fail(f"{what}: a list of keys expected, but key {i} is missing")
        keys.append(spec[i])
    if not keys:
        raise a.fail(f"{what}: at least one key expected, got none")
    return keys, named


def _style(a: Args, named: dict, what: str) -> Style:
    f = _named(a, named, STYLE_FIELDS, what)
    kind = "catmull-rom"
    if "interpolation" in f:
        kind = a.string(f["interpolation"], f"{what}.interpolation")
        if kind not in INTERPOLATIONS:
            raise a.fail(f"{what}.interpolation: one of {', '.join(repr(x) for x in INTERPOLATIONS)} expected, "
                         f"got '{kind}'")
    tcb = {}
    for name in ("tension", "continuity", "bias"):
        if name in f:
            if kind != "kochanek-bartels":
                raise a.fail(f"{what}.{name}: only with interpolation = 'kochanek-bartels' expected, "
                             f"got it with '{kind}'")
            x = a.number(f[name], f"{what}.{name}")
            if not -1 <= x <= 1:
                raise a.fail(f"{what}.{name}: a number from -1 to 1 expected, got {x:g}")
            tcb[name] = x
    flags = {}
    for name in ("ease", "constant_speed"):
        if name in f:
            if not isinstance(f[name], bool):
                raise a.fail(f"{what}.{name}: true or false expected, got {describe(f[name])}")
            flags[name] = f[name]
    return Style(kind, ease=flags.get("ease", False), constant_speed=flags.get("constant_speed", False), **tcb)


def _named(a: Args, d: dict, known: dict, what: str) -> dict:
    """Named fields, each among `known` (Args.fields' message for an unknown one)."""
    for k in d:
        if k not in known:
            raise a.fail(f"{what}: unknown field '{k}'{did_you_mean(k, known)}; known fields: {', '.join(known)}")
    return d


def _fields_of(a: Args, key, known: dict, what: str) -> dict:
    """A key's fields: its time (first value or time=) and the named ones."""
    if not is_table(key):
        raise a.fail(f"{what}: a table {{time, ...}} expected, got {describe(key)}")
    named = {k: key[k] for k in key.keys() if isinstance(k, str)}
    extra = [k for k in key.keys() if not isinstance(k, str) and k != 1]
    if extra:
        raise a.fail(f"{what}: one value before the named fields (the time) expected, got {len(extra) + 1}")
    f = _named(a, named, known, what)
    if key[1] is not None and "time" in f:
        raise a.fail(f"{what}: the time once expected (first value or time =), got both")
    t = key[1] if key[1] is not None else f.get("time")
    if t is None:
        raise a.fail(f"{what}: a time expected as its first value ({{time, ...}}, in seconds), got none")
    f["time"] = a.number(t, f"{what}.time")
    return f


def _times(a: Args, keys: list, what: str) -> None:
    for i in range(1, len(keys)):
        if not keys[i]["time"] > keys[i - 1]["time"]:
            raise a.fail(f"{what}: key {i + 1}: times increasing from key to key expected, got "
                         f"{keys[i]['time']:g} after {keys[i - 1]['time']:g}")


def _vec(a: Args, v, what: str, nonzero: bool = False) -> tuple:
    x = a.tuple(v, 3, what)
    if nonzero and not any(x):
        raise a.fail(f"{what}: a non-zero direction expected, got {{0, 0, 0}}")
    return x


class AnimationCalls:
    def gr_keyframes(self, w: Where, node=None, spec=None, *extra):
        """n:keyframes{{time, translate=, rotate= | quat=, scale=}, ..., options}: checks the
        keys, keeps the curves (self.keyframed) and returns the 12 numbers of the transform
        at the frame's time, which dag.lua pre-multiplies into the node's matrix."""
        a = Args(w, "keyframes")
        n = self._self_node(a, node, "keyframes")
        what = "argument 1 (keys)"
        if n.id in self.keyframed:
            raise a.fail(f"node '{n.name}' has keyframes already (one n:keyframes a node expected)")
        if n.matrix_close is not None:
            raise a.fail(f"node '{n.name}' moves by n:motion; a node moves by n:motion or by keyframes, "
                         "not both")
        raw, named = _key_list(a, spec, what)
        style = _style(a, named, what)
        keys = [_fields_of(a, k, KEY_FIELDS, f"{what}: key {i + 1}") for i, k in enumerate(raw)]
        _times(a, keys, what)
        chans = {"translate": [], "rotate": [], "scale": []}
        for i, f in enumerate(keys):
            at = f"{what}: key {i + 1}"
            if "rotate" in f and "quat" in f:
                raise a.fail(f"{at}: rotate or quat expected, not both")
            if not set(f) - {"time"}:
                raise a.fail(f"{at}: at least one of translate, rotate, quat, scale expected, got only the time")
            if "translate" in f:
                chans["translate"].append((f["time"], _vec(a, f["translate"], f"{at}.translate")))
            if "scale" in f:
                sc = _vec(a, f["scale"], f"{at}.scale")
                if min(sc) <= 0:
                    raise a.fail(f"{at}.scale: factors > 0 expected, got {{{sc[0]:g}, {sc[1]:g}, {sc[2]:g}}}")
                chans["scale"].append((f["time"], sc))
            if "rotate" in f:
                r = a.fields(f["rotate"], {"axis": 0, "angle": 0}, f"{at}.rotate")
                if set(r) != {"axis", "angle"}:
                    raise a.fail(f"{at}.rotate: {{axis = {{x, y, z}}, angle = degrees}} expected, missing "
                                 f"{' and '.join(sorted({'axis', 'angle'} - set(r)))}")
                axis = _vec(a, r["axis"], f"{at}.rotate.axis", nonzero=True)
                chans["rotate"].append((f["time"], axis_angle(axis, a.number(r["angle"], f"{at}.rotate.angle"))))
            if "quat" in f:
                q = a.tuple(f["quat"], 4, f"{at}.quat")
                if not math.sqrt(sum(x * x for x in q)) > 1e-12:
                    raise a.fail(f"{at}.quat: a non-zero quaternion {{w, x, y, z}} expected, got {{0, 0, 0, 0}}")
                chans["rotate"].append((f["time"], q))

        def split(c):
            return tuple(t for t, _ in c), tuple(v for _, v in c)
        kf = Keyframes(PositionChannel(*split(chans["translate"]), style) if chans["translate"] else None,
                       RotationChannel(*split(chans["rotate"]), style) if chans["rotate"] else None,
                       LinearChannel(*split(chans["scale"]), style) if chans["scale"] else None)
        t0 = self.frame_time()
        pre = n.matrix[:3].reshape(12).copy()
        m = kf.matrix(t0)
        self.keyframed[n.id] = (kf, pre, m, w)
        return m

    def keyframe_blur(self, opts: dict):
        """What flatten needs for the motion blur of keyframed nodes: (the nodes, the step
        times, the shutter they were made for); None without keyframes."""
        if not self.keyframed:
            return None
        shutter = tuple(self.rt.shutter or opts.get("shutter") or (0.0, 0.0))
        return self.keyframed, shutter_times(self.frame_time(), shutter), shutter

    def frame_time(self) -> float:
        """The render's time: the `time` the animation globals give (docs/animation.md)."""
        return float(self.rt.globals.get("time", 0.0))

    def gr_camera_path(self, w: Where, spec=None, *extra):
        """gr.camera_path{{time, eye=, view=, up=}, ..., options}: eye, view and up at the
        frame's time, for gr.render."""
        a = Args(w, "gr.camera_path")
        what = "argument 1 (keys)"
        raw, named = _key_list(a, spec, what)
        style = _style(a, named, what)
        keys = [_fields_of(a, k, CAMERA_KEY_FIELDS, f"{what}: key {i + 1}") for i, k in enumerate(raw)]
        _times(a, keys, what)
        eyes, frames = [], []
        for i, f in enumerate(keys):
            at = f"{what}: key {i + 1}"
            for name in ("eye", "view", "up"):
                if name not in f:
                    raise a.fail(f"{at}: eye, view and up expected, missing {name}")
            eye = _vec(a, f["eye"], f"{at}.eye")
            view = _vec(a, f["view"], f"{at}.view", nonzero=True)
            up = _vec(a, f["up"], f"{at}.up", nonzero=True)
            c = (view[1] * up[2] - view[2] * up[1], view[2] * up[0] - view[0] * up[2], view[0] * up[1] - view[1] * up[0])
            if sum(x * x for x in c) <= 1e-20 * sum(x * x for x in view) * sum(x * x for x in up):
                raise a.fail(f"{at}.up: a direction not parallel to the view expected, got "
                             f"{{{up[0]:g}, {up[1]:g}, {up[2]:g}}} along {{{view[0]:g}, {view[1]:g}, {view[2]:g}}}")
            eyes.append(eye)
            frames.append(camera_frame(view, up))
        times = tuple(f["time"] for f in keys)
        path = CameraPath(PositionChannel(times, tuple(eyes), style), RotationChannel(times, tuple(frames), style))
        eye, view, up = path.at(self.frame_time())
        self.camera_paths.append((path, (eye, view, up)))
        return (len(self.camera_paths), *eye, *view, *up)

    def camera_blur(self, path_id, eye, view, up, opts: dict) -> list | None:
        """The camera's eye, view and up at the steps over the shutter (rows of 9), when
        gr.render got the eye, view and up tables of gr.camera_path call `path_id` as that
        call made them and the shutter is open; None otherwise (a camera that stands still)."""
        if not path_id:
            return None
        path, made = self.camera_paths[int(path_id) - 1]
        if (tuple(eye), tuple(view), tuple(up)) != tuple(tuple(x) for x in made):
            return None   # the script changed them since: the camera it gave, standing still
        shutter = tuple(self.rt.shutter or opts.get("shutter") or (0.0, 0.0))
        times = shutter_times(self.frame_time(), shutter)
        return None if times is None else [[*e, *v, *u] for e, v, u in map(path.at, times)]
