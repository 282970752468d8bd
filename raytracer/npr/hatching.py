"""Pen-and-ink hatching driven by the shading (npr's hatching=true).

The image becomes white paper with ink strokes. A pixel's darkness D is one minus the
luminance of the linear image (times 2^exposure, clipped to [0, 1]). Its ink covers a share
D of the paper: under a third dark, one layer of parallel strokes (at 45 degrees); darker,
two layers crossed; past two thirds, three. Each of n layers is a set of parallel stripes
PERIOD pixels apart, each covering a share a of its period, with 1 - (1 - a)^n = D, so the
layers together cover D. A stripe's coverage of a pixel is its exact share of the pixel's
footprint across the stripes (a box of one pixel): the strokes are anti-aliased, and a
region of even darkness D is inked by D on average. The background is paper."""
from __future__ import annotations

import math

import numpy as np

PERIOD = 6.0                           # pixels between a layer's strokes
ANGLES = (45.0, -45.0, 0.0)            # the layers' directions, degrees from the image's x axis
LUMINANCE = (0.2126, 0.7152, 0.0722)   # Rec. 709


def darkness(image: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    y = np.clip((image * np.float32(2.0 ** exposure)) @ np.asarray(LUMINANCE, np.float32), 0, 1)
    return 1 - y


def _stripes(s: np.ndarray, share: np.ndarray) -> np.ndarray:
    """The share of [s - 1/2, s + 1/2] inside stripes [k P, k P + share P)."""
    on = share * PERIOD

    def inked_below(x):   # ink along the s axis from 0 to x
        return np.floor(x / PERIOD) * on + np.minimum(np.mod(x, PERIOD), on)
    return inked_below(s + 0.5) - inked_below(s - 0.5)


def ink(dark: np.ndarray) -> np.ndarray:
    """(H, W) share of each pixel inked for darkness (H, W)."""
    h, w = dark.shape
    y, x = np.mgrid[0:h, 0:w].astype(np.float64) + 0.5
    layers = 1 + (dark > 1 / 3).astype(np.int32) + (dark > 2 / 3).astype(np.int32)
    share = 1 - (1 - dark.astype(np.float64)) ** (1.0 / layers)
    paper = np.ones((h, w))
    for k, angle in enumerate(ANGLES):
        a = math.radians(angle)
        s = x * math.cos(a) + y * math.sin(a) + k * PERIOD / 3   # each layer's strokes offset
        cover = np.where(layers > k, _stripes(s, share), 0.0)
        paper *= 1 - cover
    return (1 - paper).astype(np.float32)


def hatch(image: np.ndarray, surface: np.ndarray, colour, exposure: float = 0.0) -> np.ndarray:
    """The image hatched in ink `colour` on white paper; surface (H, W): the share of each
    pixel that is some surface (the rest, background, is paper)."""
    c = (ink(darkness(image, exposure)) * surface)[..., None]
    paper = np.float32(2.0 ** -exposure)   # white once the exposure is applied
    return (paper * (1 - c) + np.asarray(colour, np.float32) * c).astype(np.float32)
