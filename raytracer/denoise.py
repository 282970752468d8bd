"""Denoising (render option `denoise=true`, `--denoise`): Intel Open Image Denoise (OIDN),
on the CPU, through `pyoidn` (a dependency: its wheel bundles the library).

OIDN's network expects each pixel's noise to be its own: a reconstruction filter wider than
a pixel (the Gaussian, Mitchell, the tent) spreads a sample over its neighbours, and OIDN
then takes the correlated noise for detail and keeps it (the Cornell box at 16 spp,
Gaussian-filtered: RMSE 0.0121 before, 0.0114 after). So it is given the box-filtered
beauty, each pixel the mean of its own samples, which the film keeps beside the user's
filtered image when denoising (ext/film/film.h, FilmRows::beauty), with the albedo and
normal of the primary hits (the film's AOVs, also per pixel). Its output replaces the
image; the noisy one stays an EXR layer (driver.py).

OIDN on the CPU gives the same bits at any thread count (checked by tests/test_denoise.py),
so a denoised image is as deterministic as the render.
"""
from __future__ import annotations

import atexit
import threading

import numpy as np

from raytracer.errors import RtError

_lock = threading.Lock()
_filters: dict[int, tuple] = {}   # threads -> (pyoidn module, device, filter), built once a process


def _oidn():
    """The pyoidn module, or a one-line RtError saying why it cannot be used."""
    try:
        import pyoidn  # deferred: 0.1 s and a 90 MB library, only when denoising
    except (ImportError, OSError) as e:
        raise RtError(f"denoise: Intel Open Image Denoise is not available ({type(e).__name__}: "
                      f"{str(e).splitlines()[0] if str(e) else 'no message'}); it comes with rt's "
                      f"dependency pyoidn: pip install pyoidn") from None
    return pyoidn


def version() -> str:
    """'Intel Open Image Denoise 2.5.1' (the library pyoidn bundles)."""
    from pyoidn.version import oidn_version  # deferred, as _oidn
    return f"Intel Open Image Denoise {oidn_version}"


def _check(device, what: str) -> None:
    error = device.get_error()
    if error:
        raise RtError(f"denoise: Intel Open Image Denoise failed to {what}: {error}")


def _filter(threads: int):
    """A committed CPU device and RT filter using `threads` threads (0: every core)."""
    if threads not in _filters:
        pyoidn = _oidn()
        device = pyoidn.Device(pyoidn.OIDN_DEVICE_TYPE_CPU)
        if threads:
            device.set_int("numThreads", threads)
        device.set_bool("setAffinity", False)   # the machine is shared: no pinning to cores
        device.commit()
        _check(device, "start")
        flt = pyoidn.Filter(device, pyoidn.OIDN_FILTER_TYPE_RT)
        _check(device, "make its filter")
        _filters[threads] = (pyoidn, device, flt)
    return _filters[threads]


def check(threads: int = 0) -> None:
    """Fail now, before a render, if denoising will not work (pyoidn missing or broken)."""
    with _lock:
        _filter(threads)


def denoise(color: np.ndarray, albedo: np.ndarray, normal: np.ndarray, threads: int = 0) -> np.ndarray:
    """The denoised (H, W, 3) float32 linear image of `color` (linear HDR radiance), guided by
    the primary hits' `albedo` (in [0, 1]) and `normal` (unit or zero), all (H, W, 3)."""
    color = np.ascontiguousarray(np.nan_to_num(color, nan=0.0, posinf=0.0, neginf=0.0), np.float32)
    albedo = np.ascontiguousarray(np.clip(albedo, 0.0, 1.0), np.float32)
    normal = np.ascontiguousarray(np.clip(normal, -1.0, 1.0), np.float32)
    out = np.zeros_like(color)
    with _lock:
        pyoidn, device, flt = _filter(threads)
        fmt = pyoidn.OIDN_FORMAT_FLOAT3
        flt.set_image(pyoidn.OIDN_IMAGE_COLOR, color, fmt)
        flt.set_image(pyoidn.OIDN_IMAGE_ALBEDO, albedo, fmt)
        flt.set_image(pyoidn.OIDN_IMAGE_NORMAL, normal, fmt)
        flt.set_image(pyoidn.OIDN_IMAGE_OUTPUT, out, fmt)
        flt.set_bool("hdr", True)   # radiance, not display values: the tone curve comes after
        flt.set_quality(pyoidn.OIDN_QUALITY_HIGH)
        flt.commit()
        _check(device, "set up")
        flt.execute()
        _check(device, "denoise")
    return np.maximum(out, 0.0)


@atexit.register
def _release() -> None:
    """The filters before their devices, before the library is unloaded."""
    for _, device, flt in _filters.values():
        flt.release()
        device.release()
    _filters.clear()


def denoise_layers(layers: dict, threads: int = 0) -> np.ndarray:
    """The denoised image of a render's layers (driver.py): the box-filtered beauty
    ('noisy_box', or 'noisy' when the filter was the box) with 'albedo' and 'normal'."""
    color = layers.get("noisy_box", layers["noisy"])
    return denoise(color, layers["albedo"], layers["normal"], threads)
