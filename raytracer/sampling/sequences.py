"""The sample values of rt in numpy: u(seed, pixel, sample, dimension), pure functions of
their arguments, vectorised over arrays of pixels and samples. ext/sampling/sampler.h is
the same definition in C++ (the core draws the dimensions past the camera's from it);
tests/test_sampling.py checks that the two agree bit for bit.

Dimensions: 0,1 film x,y; 2,3 lens u,v; 4 time; 5-7 reserved; 8 and up belong to the
integrators (a spherical light's shadow ray k takes an even-odd pair, ext/integrators/whitted.cpp).

- `random_value`: an independent uniform from a hash of (seed, pixel, sample, dim).
- `sobol_value`: Owen-scrambled Sobol (Burley 2020, "Practical Hash-based Owen
  Scrambling"), padded in groups of four dimensions: dims 4g..4g+3 share a shuffled sample
  index, so film x,y and lens u,v are one 4-D Sobol net; each group of each pixel has its
  own shuffle and scramble.
All arithmetic is uint32 with wrap-around, as in C++.
"""
from __future__ import annotations

import numpy as np

from raytracer import _core

U32 = np.uint32
# uint32 wrap-around is the definition; numpy warns about it for 0-d (scalar) operands.
_wraps = np.errstate(over="ignore")
SAMPLERS = _core.SamplerKind.__members__        # name -> kind (ext/sampling/sampler.h)
STRATIFIED, SOBOL = _core.SamplerKind.stratified, _core.SamplerKind.sobol


def fold_seed(seed: int) -> int:
    """A seed of any size as the 32 bits the hashes take (both layers use this value)."""
    seed = int(seed)
    lo, hi = seed & 0xFFFFFFFF, seed >> 32
    while hi:
        lo ^= int(mix32(np.array([hi & 0xFFFFFFFF], U32))[0])
        hi >>= 32
    return lo


@_wraps
def mix32(x: np.ndarray) -> np.ndarray:
    """Chris Wellons' lowbias32 hash, in place on a uint32 array (returned)."""
    x ^= x >> U32(16)
    x *= U32(0x7FEB352D)
    x ^= x >> U32(15)
    x *= U32(0x846CA68B)
    x ^= x >> U32(16)
    return x


def hash3(a, b, c) -> np.ndarray:
    """mix32(a ^ mix32(b ^ mix32(c + 0x9e3779b9))), broadcasting scalars and arrays."""
    h = mix32(np.asarray(c, U32) + U32(0x9E3779B9))
    h = mix32(h ^ np.asarray(b, U32))
    return mix32(h ^ np.asarray(a, U32))


def reverse_bits(x: np.ndarray) -> np.ndarray:
    x = ((x >> U32(1)) & U32(0x55555555)) | ((x & U32(0x55555555)) << U32(1))
    x = ((x >> U32(2)) & U32(0x33333333)) | ((x & U32(0x33333333)) << U32(2))
    x = ((x >> U32(4)) & U32(0x0F0F0F0F)) | ((x & U32(0x0F0F0F0F)) << U32(4))
    x = ((x >> U32(8)) & U32(0x00FF00FF)) | ((x & U32(0x00FF00FF)) << U32(8))
    return (x >> U32(16)) | (x << U32(16))


@_wraps
def laine_karras(x: np.ndarray, seed) -> np.ndarray:
    x = x + np.asarray(seed, U32)
    x ^= x * U32(0x6C50B47C)
    x ^= x * U32(0xB82F1E52)
    x ^= x * U32(0xC7AFE638)
    x ^= x * U32(0x8D22F6E6)
    return x


def owen_scramble(x: np.ndarray, seed) -> np.ndarray:
    return reverse_bits(laine_karras(reverse_bits(x), seed))


def _sobol_matrices() -> np.ndarray:
    """(4, 32) generator columns: van der Corput, then Joe-Kuo d = 2, 3, 4."""
    v = np.zeros((4, 32), np.uint64)
    v[0] = [1 << (31 - k) for k in range(32)]
    for d, (s, a, m0) in enumerate([(1, 0, [1]), (2, 1, [1, 3]), (3, 1, [1, 3, 1])], start=1):
        m = list(m0)
        for k in range(s, 32):
            x = m[k - s] ^ (m[k - s] << s)
            for j in range(1, s):
                if (a >> (s - 1 - j)) & 1:
                    x ^= m[k - j] << j
            m.append(x)
        v[d] = [(m[k] << (31 - k)) & 0xFFFFFFFF for k in range(32)]
    return v.astype(U32)


SOBOL_MATRICES = _sobol_matrices()


def sobol(index: np.ndarray, dim: int) -> np.ndarray:
    """Unscrambled 32-bit Sobol points of one of the first four dimensions."""
    index = np.asarray(index, U32)
    x = np.zeros(index.shape, U32)
    top = int(index.max()).bit_length() if index.size else 0
    for k in range(top):
        x ^= np.where((index >> U32(k)) & U32(1), SOBOL_MATRICES[dim, k], U32(0))
    return x


def to_unit(x: np.ndarray) -> np.ndarray:
    """24 bits to float32 in [0, 1): exact, never 1."""
    return (x >> U32(8)).astype(np.float32) * np.float32(1.0 / 16777216.0)


def random_value(seed: int, pixel, sample, dim: int) -> np.ndarray:
    d = mix32(np.asarray(dim * 0x85EBCA6B + 1 & 0xFFFFFFFF, U32).reshape(1))[0]
    return to_unit(mix32(hash3(seed, pixel, sample) ^ d))


def sobol_group_index(seed: int, pixel, sample, group: int) -> tuple[np.ndarray, np.ndarray]:
    """(group seed, shuffled sample index) shared by the four dimensions of a group."""
    group_seed = hash3(seed, pixel, group)
    return group_seed, owen_scramble(np.asarray(sample, U32), group_seed)


def sobol_from_group(group_seed: np.ndarray, index: np.ndarray, dim: int) -> np.ndarray:
    return to_unit(owen_scramble(sobol(index, dim & 3), mix32(group_seed ^ U32(dim & 3))))


def sobol_value(seed: int, pixel, sample, dim: int) -> np.ndarray:
    group_seed, index = sobol_group_index(seed, pixel, sample, dim >> 2)
    return sobol_from_group(group_seed, index, dim)


def sample_value(kind: int, seed: int, pixel, sample, dim: int) -> np.ndarray:
    return (sobol_value if kind == SOBOL else random_value)(seed, pixel, sample, dim)


@_wraps
def permute(i, n: int, p) -> np.ndarray:
    """Kensler's hashed permutation: element i of a permutation of 0..n-1 chosen by p.
    Cycle-walking: values that land past n go round again, as in the C++ loop."""
    x = np.array(i, U32).reshape(-1)
    q = np.array(np.broadcast_to(np.asarray(p, U32), x.shape))
    w = n - 1
    for k in (1, 2, 4, 8, 16):
        w |= w >> k
    w = U32(w)
    out = np.empty_like(x)
    todo = np.arange(x.size)
    while todo.size:
        x ^= q; x *= U32(0xE170893D); x ^= q >> U32(16); x ^= (x & w) >> U32(4); x ^= q >> U32(8)
        x *= U32(0x0929EB3F); x ^= q >> U32(23); x ^= (x & w) >> U32(1); x *= U32(1) | q >> U32(27)
        x *= U32(0x6935FA69); x ^= (x & w) >> U32(11); x *= U32(0x74DCB303); x ^= (x & w) >> U32(2)
        x *= U32(0x9E501CC3); x ^= (x & w) >> U32(2); x *= U32(0xC860A3DF); x &= w; x ^= x >> U32(5)
        done = x < U32(n)
        out[todo[done]] = ((x[done].astype(np.uint64) + q[done]) % n).astype(U32)
        keep = ~done
        todo, x, q = todo[keep], x[keep], q[keep]
    return out
