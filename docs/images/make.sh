#!/bin/sh
# Regenerates the images of docs/sampling.md (run from the repository root, about a minute).
set -e
D=docs/images
python3 -m raytracer scenes/dof.lua -q -o $D/dof.png
python3 -m raytracer scenes/environment.lua -q -o $D/environment.png
python3 -m raytracer scenes/cameras.lua -q -o "$D/cameras_%d.png"
python3 -m raytracer scenes/soft_shadows.lua -q -o "$D/soft_shadows_%d.png"
python3 -m raytracer scenes/motion_blur.lua -q -o $D/motion_blur.png
python3 -m raytracer scenes/area_light.lua -q -o $D/area_light.png
python3 -m raytracer scenes/glossy.lua -q -o $D/glossy.png
python3 -m raytracer scenes/emitters.lua -q -o $D/emitters.png
# Tone curves: the environment scene through clamp, srgb and filmic, one stop brighter.
for t in clamp srgb filmic; do
  python3 -m raytracer scenes/environment.lua -q --size 240x120 --tonemap $t --exposure 1 -o $D/tonemap_$t.png
done
# Filters: a 4x crop of the mirrors scene's edges at 16 spp.
for f in box tent gaussian mitchell; do
  python3 -m raytracer scenes/mirrors.lua -q --size 160x120 --spp 16 --filter $f -o $D/filter_$f.png
done
# Samplers at 4 spp, against each other.
for s in stratified sobol; do
  python3 -m raytracer scenes/dof.lua -q --size 240x135 --spp 4 --sampler $s -o $D/sampler_$s.png
done
# Adaptive sampling: the dof scene at most 256 spp, and the samples each pixel took.
python3 -m raytracer scenes/dof.lua -q --size 240x135 --spp 256 --min-spp 16 --noise-threshold 0.01 -o /tmp/rt_adaptive.exr
python3 - <<'PY'
import numpy as np, OpenEXR
from PIL import Image
from raytracer.imageio.write import write_image
with OpenEXR.File("/tmp/rt_adaptive.exr") as f:
    rgb, n = f.channels()["RGB"].pixels.copy(), f.channels()["samples"].pixels.copy()
write_image("docs/images/adaptive.png", rgb)
Image.fromarray((255 * np.log2(n) / np.log2(256)).astype(np.uint8)).save("docs/images/adaptive_samples.png")
print("samples a pixel: min %d, mean %.1f, max %d" % (n.min(), n.mean(), n.max()))
PY
# Denoising: the Cornell box at 16 spp as rendered and denoised, side by side.
python3 -m raytracer scenes/cornell.lua -q --size 256x256 --spp 16 --denoise -o /tmp/rt_denoise.exr
python3 - <<'PY'
import numpy as np, OpenEXR
from raytracer.imageio.write import write_image
with OpenEXR.File("/tmp/rt_denoise.exr") as f:
    rgb, noisy = f.channels()["RGB"].pixels.copy(), f.channels()["noisy"].pixels.copy()
gap = np.ones((rgb.shape[0], 4, 3), np.float32)
write_image("docs/images/denoise.png", np.concatenate([noisy, gap, rgb], axis=1), tonemap="srgb")
PY
python3 -m raytracer scenes/procedural.lua -q -o $D/procedural.png
python3 -m raytracer scenes/modelling.lua -q -o $D/modelling.png
# Keyframes (docs/animation.md): frames 1, 7, ..., 43 of the keyframes animation at 160x100,
# and the arc-blur example of the "Keyframes" section.
python3 -m raytracer scenes/animation/keyframes.lua -q --frames 1-43 --size 160x100 -o /tmp/rt_kf_%04d.png
python3 - <<'PY'
from PIL import Image
frames = [Image.open(f"/tmp/rt_kf_{i:04d}.png") for i in range(1, 44, 6)]
sheet = Image.new("RGB", (4 * 160, 2 * 100))
for k, im in enumerate(frames):
    sheet.paste(im, ((k % 4) * 160, (k // 4) * 100))
sheet.save("docs/images/keyframes_frames.png")
PY
python3 - <<'PY'
import re, subprocess, sys, tempfile, pathlib
code = re.search(r"<!-- example: keyframes_arc -->\s*```lua\n(.*?)```", open("docs/animation.md").read(), re.S).group(1)
with tempfile.TemporaryDirectory() as tmp:
    (pathlib.Path(tmp) / "arc.lua").write_text(code)
    subprocess.run([sys.executable, "-m", "raytracer", f"{tmp}/arc.lua", "-q", "-o", "docs/images/keyframes_arc.png"], check=True)
PY
