"""The planners' open list: an array binary heap holding each open cell once (decrease-key).

``keys`` and ``items`` are the heap (kept across searches by the planner); ``state[cell]`` is
``base`` plus the cell's place in the heap while it is open, so a cheaper way in can lower its
key in place (:func:`_sift_up` from its place) instead of pushing a duplicate.
"""

from __future__ import annotations

import numpy as np

from cogarch.kernels import njit


@njit(cache=True)
def _sift_up(keys: np.ndarray, items: np.ndarray, state: np.ndarray, base: int,
             i: int) -> None:
    """Move heap entry ``i`` up to its place; each moved cell's state (``base`` + its heap
    position) follows it."""
    key = keys[i]
    item = items[i]
    while i > 0:
        up = (i - 1) >> 1
        if keys[up] <= key:
            break
        keys[i] = keys[up]
        items[i] = items[up]
        state[items[i]] = base + i
        i = up
    keys[i] = key
    items[i] = item
    state[item] = base + i


@njit(cache=True)
def _pop_min(keys: np.ndarray, items: np.ndarray, state: np.ndarray, base: int,
             size: int) -> int:
    """Remove the heap's top (returned); the last entry sifts down from the root."""
    top = items[0]
    size -= 1
    if size == 0:
        return top
    key = keys[size]
    item = items[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and keys[child + 1] < keys[child]:
            child += 1
        if keys[child] >= key:
            break
        keys[i] = keys[child]
        items[i] = items[child]
        state[items[i]] = base + i
        i = child
    keys[i] = key
    items[i] = item
    state[item] = base + i
    return top
