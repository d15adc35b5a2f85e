"""The deterministic test arrays of tests/protocol/pattern.hpp, built identically in Python."""
import numpy as np

_SPECIAL = np.array([0x8000000000000000, 0x0000000000000001, 0x7FEFFFFFFFFFFFFF,
                     0x7FF8000000000123], dtype="<u8").view("<f8")


def pattern(n, components, window, salt):
    i = np.arange(n, dtype=np.uint64).reshape(-1, 1)
    c = np.arange(components, dtype=np.uint64).reshape(1, -1)
    v = ((i * 131 + window * 17 + c * 7 + salt * 1009) % 1000003).astype("<f8") / 1024.0 - 400.0
    k = min(n, 4)
    v[:k, 0] = _SPECIAL[:k]
    return v


def same_bits(a, b):
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.shape == b.shape and a.tobytes() == b.tobytes()
