"""The wire's JSON (orjson, else the json module) gives what the json module gives."""

from __future__ import annotations

import dataclasses
import datetime
import json
import math

import numpy as np
import pytest

from cogarch.transport import wire_json
from cogarch.transport.wire_json import from_json, to_json


@pytest.fixture(params=["orjson", "json module"])
def codec(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    if request.param == "orjson":
        pytest.importorskip("orjson")
    else:
        monkeypatch.setattr(wire_json, "orjson", None)
    return request.param


@dataclasses.dataclass
class Pose:
    x: float


def test_values_travel_as_the_json_module_reads_them(codec: str) -> None:
    value = {"type": "person", "mood": "negat\u00efve", "i": 2 ** 62, "big": 2 ** 70,
             "velocity": np.array([0.31, -0.12]), "seen": np.float32(0.5), "ok": np.bool_(True),
             "n": np.int64(3), "tags": {"b", "a"}, "pair": (1, 2), "none": None, 3: "int key",
             "matrix": np.eye(4)[:, :2]}  # not contiguous: through tolist()
    text = to_json(value)
    assert json.loads(text) == from_json(text.encode()) == {
        "type": "person", "mood": "negat\u00efve", "i": 2 ** 62, "big": 2 ** 70,
        "velocity": [0.31, -0.12], "seen": 0.5, "ok": True, "n": 3, "tags": ["a", "b"],
        "pair": [1, 2], "none": None, "3": "int key", "matrix": np.eye(4)[:, :2].tolist()}
    assert " " not in to_json({"a": [1, 2]})  # compact


@pytest.mark.parametrize("value", [Pose(1.0), datetime.datetime(2026, 1, 1), object()])
def test_what_is_not_json_is_refused_as_by_the_json_module(codec: str, value: object) -> None:
    with pytest.raises(TypeError, match="is not JSON"):
        to_json({"a": value})


def test_non_finite_floats_and_both_writers_are_read(codec: str) -> None:
    assert math.isnan(from_json(b'{"x": NaN}')["x"])  # from a json-module writer
    sent = from_json(to_json({"x": math.inf}))["x"]
    assert sent is None or sent == math.inf  # orjson: null (JSON has no infinity)
    with pytest.raises(ValueError):
        from_json(b"not json")
    with pytest.raises(ValueError):
        from_json(b'{"a": "\xff"}')
