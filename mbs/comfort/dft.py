"""FFT helpers of the comfort package (numpy only): smooth FFT lengths, long convolutions, leading DFT bins.

The weighting filter and the band spectrum run through numpy's FFT, so that the comfort command does not
need scipy.signal (0.7 s to import).
"""

from __future__ import annotations

import numpy as np

__all__ = ["fast_length", "largest_prime_factor", "convolve", "power_sum_head"]


def fast_length(n: int) -> int:
    """Smallest 2^a 3^b 5^c >= n."""
    best = 1 << max(0, (n - 1).bit_length())
    f5 = 1
    while f5 < best:
        f35 = f5
        while f35 < best:
            f = f35
            while f < n:
                f *= 2
            best = min(best, f)
            f35 *= 3
        f5 *= 5
    return best


def convolve(x: np.ndarray, a: np.ndarray, start: int, n: int) -> np.ndarray:
    """Samples ``start .. start + n - 1`` of the full convolution of ``x`` and ``a`` (FFT, overlap-add)."""
    need = start + n
    x = x[:need]
    a = a[:need]
    K = a.size
    if x.size + K - 1 <= 1 << 20:
        F = fast_length(x.size + K - 1)
    else:
        F = fast_length(max(8 * K, 1 << 16))
    B = F - K + 1                     # input samples per block
    nb = -(-x.size // B)
    xb = np.zeros(nb * B)
    xb[:x.size] = x
    Y = np.fft.irfft(np.fft.rfft(xb.reshape(nb, B), F, axis=1) * np.fft.rfft(a, F), F, axis=1)
    y = np.zeros(nb * B + K - 1)
    for i in range(nb):
        y[i * B:i * B + F] += Y[i]
    return y[start:need]


def largest_prime_factor(n: int) -> int:
    p, f = 1, 2
    while f * f <= n:
        while n % f == 0:
            p, n = f, n // f
        f += 1
    return max(p, n)


def power_sum_head(seg: np.ndarray, k: int) -> np.ndarray:
    """``sum over rows of |DFT(row)|^2`` at bins ``0 .. k-1`` of real rows of length N.

    For lengths with a large prime factor, where a full FFT is ten times slower than at a smooth length:
    two rows go into one complex sequence ``z = x1 + i x2`` (``|X1|^2 + |X2|^2 = (|Z_k|^2 + |Z_-k|^2) / 2``),
    and the bins ``-(k-1) .. k-1`` of ``Z`` come from Bluestein's identity ``nk = (n^2 + k^2 - (k - n)^2) / 2``:
    a chirp-modulated convolution done with smooth-length FFTs. The chirp's phase is reduced modulo 2 pi
    in integers, so every term is as accurate as in a direct FFT."""
    rows, N = seg.shape
    if rows % 2:
        seg = np.vstack([seg, np.zeros((1, N))])
    z = seg[0::2] + 1j * seg[1::2]
    P = fast_length(N + 2 * k - 2)
    m = np.arange(N + k - 1, dtype=np.int64)
    chirp = np.exp(-1j * np.pi * ((m * m) % (2 * N)) / N)      # exp(-i pi m^2 / N)
    b = np.zeros(P, dtype=np.complex128)
    b[:k] = np.conj(chirp[:k])                                   # lags 0 .. k-1
    b[P - (N + k - 2):] = np.conj(chirp[1:N + k - 1])[::-1]      # lags -(N+k-2) .. -1
    y = np.fft.ifft(np.fft.fft(z * chirp[:N], P, axis=1) * np.fft.fft(b), axis=1)
    yp = y[:, :k]                                                # bins 0 .. k-1 (up to a unit factor)
    yn = y[:, (P - np.arange(k)) % P]                            # bins 0, -1, .. -(k-1)
    return 0.5 * np.sum(yp.real**2 + yp.imag**2 + yn.real**2 + yn.imag**2, axis=0)
