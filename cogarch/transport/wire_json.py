"""The JSON of the wire: orjson when installed (the ``dist`` extra), the standard library else.

Every change-feed message is JSON. Encoding a person update with the standard library costs
about ten times what orjson does, and decoding three times (benchmarks/bench_transport.py
measures both, and the end-to-end effect), so the transport uses orjson and falls back to the
``json`` module when orjson is missing (the base install, in-process buses) or refuses a value
(an integer beyond 64 bits), so the two give the same result and the same errors for what
a user hands over:

- numpy arrays and scalars become lists and numbers, sets sorted lists;
- anything else that is not JSON (a dataclass, a datetime, an object) raises ``TypeError``;
- non-finite floats: orjson writes ``null`` (JSON has no NaN), the ``json`` module ``NaN``;
  both decoders read both.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

try:
    import orjson
except ImportError:  # the base install: the standard library only
    orjson = None  # type: ignore[assignment]


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (set, frozenset)):
        return sorted(value)
    raise TypeError(f"a {type(value).__name__} is not JSON (use numbers, strings, lists, dicts)")


_ENCODER = json.JSONEncoder(default=_plain, separators=(",", ":"))
# Dataclasses and datetimes go to ``_plain`` (which refuses them, as the json module does).
_OPTIONS = 0 if orjson is None else (orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS
                                     | orjson.OPT_PASSTHROUGH_DATACLASS
                                     | orjson.OPT_PASSTHROUGH_DATETIME)


def to_json(value: Any) -> str:
    """Compact JSON text, with numpy values as plain numbers and lists.

    Raises:
        TypeError: a value that is not JSON (numbers, strings, lists, dicts, numpy).
    """
    if orjson is not None:
        try:
            return orjson.dumps(value, default=_plain, option=_OPTIONS).decode()
        except orjson.JSONEncodeError:
            pass  # the json module says why in its words, or copes (an int beyond 64 bits)
    return _ENCODER.encode(value)


def to_json_bytes(value: Any) -> bytes:
    """:func:`to_json` as UTF-8 bytes (what goes on the wire: no decode and encode again)."""
    if orjson is not None:
        try:
            return orjson.dumps(value, default=_plain, option=_OPTIONS)
        except orjson.JSONEncodeError:
            pass
    return _ENCODER.encode(value).encode()


def from_json(payload: bytes | str) -> Any:
    """The value of JSON text.

    Raises:
        ValueError: not JSON (``json.JSONDecodeError``) or, for bytes, not UTF-8.
    """
    if orjson is not None:
        try:
            return orjson.loads(payload)
        except orjson.JSONDecodeError:
            pass  # NaN from a json-module writer, or not JSON: the json module decides
    return json.loads(payload)
