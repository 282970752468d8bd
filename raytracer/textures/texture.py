"""The texture object of the gr API and the core's texture it becomes (_core.Texture,
ext/textures/texture.h). A texture is a value: once made it never changes, and one texture
may be given to any number of nodes.

Its fields and their defaults are the core's (_core.Texture.fields): the class is made
from them; here `kind` is the name (a key of KINDS) and `path` the image file it came from."""
from __future__ import annotations

import dataclasses

from raytracer import _core

RGB = tuple[float, float, float]

KINDS = _core.TextureKind.__members__   # name -> the core's TextureKind


def _texture_class():
    default = _core.Texture()
    fields = [("kind", str)]
    for f in _core.Texture.fields:
        if f == "kind":
            continue
        value = getattr(default, f)
        fields.append((f, object, dataclasses.field(default_factory=list) if isinstance(value, list)
                       else dataclasses.field(default=value)))
    fields.append(("path", str, dataclasses.field(default="")))
    # An image's colour space (gr-api.md section 3, "Colour of image textures"): 'srgb'
    # decodes its 8-bit values to linear, 'linear' takes them as stored, 'auto' decides by
    # the render's output (decoded where the output encodes back to sRGB). `source` is the
    # file found, and `linear_levels` its pyramid read as stored, for 'auto'.
    fields.append(("colorspace", str, dataclasses.field(default="srgb")))
    fields.append(("source", object, dataclasses.field(default=None)))

    def as_core(self, linear_output: bool = False) -> _core.Texture:
        """The core's texture: every field, the kind by its TextureKind. linear_output: the
        render's output curve is the classic linear clamp (an 'auto' image is then read as
        stored, so that its pixel values come out as they were)."""
        values = {f: getattr(self, f) for f in _core.Texture.fields}
        values["kind"] = KINDS[self.kind]
        if self.colorspace == "auto" and linear_output and self.source is not None:
            from raytracer.textures.image import load_levels  # deferred: Pillow, only for images
            values["levels"] = load_levels(self.source, decode_srgb=False)
        return _core.Texture(**values)

    cls = dataclasses.make_dataclass("Texture", fields, eq=False, namespace={"as_core": as_core, "__doc__": (
        "A texture: an image (its mip pyramid in `levels`, float32 (H, W, 3) each) or a "
        "procedural solid texture (checker, noise, marble, wood: colours a and b, octaves, "
        "frequency, turbulence), placed by scale and offset.")})
    cls.__module__ = __name__
    return cls


Texture = _texture_class()
