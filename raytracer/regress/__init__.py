"""Reference-image regression: compare renders with references (FLIP, RMSE, PSNR, worst
pixel, heat map), `rt diff`, and `assert_image_matches` for golden-image tests."""
from raytracer.regress.golden import assert_image_matches
from raytracer.regress.metrics import ImageDiff, compare, load_image

__all__ = ["ImageDiff", "assert_image_matches", "compare", "load_image"]
