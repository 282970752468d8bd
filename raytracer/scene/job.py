"""One gr.render call, captured when the script made it: the flattened scene as it stood
then, the camera, lights and options. Rendering happens after the whole script has run."""
from __future__ import annotations

from dataclasses import dataclass, field

from raytracer import _core, settings
from raytracer.scene.flatten import FlatScene
from raytracer.scene.materials import PointLight
from raytracer.scene.nodes import Where

Vec3 = tuple[float, float, float]

# gr.render's lens types: name -> the core's LensType (ext/cameras/camera.h).
LENS_TYPES = _core.LensType.__members__


@dataclass
class RenderJob:
    where: Where                 # the gr.render call
    flat: FlatScene
    output: str                  # file name as the script gave it
    width: int
    height: int
    eye: Vec3
    view: Vec3                   # a direction, not a target
    up: Vec3
    fovy: float                  # vertical field of view, degrees
    ambient: Vec3
    lights: list[PointLight]
    options: dict = field(default_factory=dict)  # the 11th argument's fields
    camera_path: list | None = None  # a moving camera's eye, view, up at the shutter's steps (lua/animate.py)

    def camera(self, width: int | None = None, height: int | None = None, lens: dict | None = None) -> dict:
        """The core's camera dict. `lens` holds the lens table's fields (type, aperture,
        focal_distance, fov); focal_distance defaults to the length of the view vector."""
        lens = {**{k: s.default for k, s in settings.LENS.items() if s.default is not None}, **(lens or {})}
        view_length = sum(x * x for x in self.view) ** 0.5
        return {"eye": self.eye, "view": self.view, "up": self.up, "fovy": self.fovy,
                "width": width or self.width, "height": height or self.height,
                "lens": LENS_TYPES[lens["type"]], "aperture": lens["aperture"],
                "focal_distance": lens.get("focal_distance", view_length), "fov": lens["fov"],
                "path": self.camera_path}
