"""The data hub stub: shop list loading, validation and the target floor."""

from __future__ import annotations

import json

import pytest

from cogarch.elevator.datahub import DataHub
from cogarch.errors import ConfigError

SHOPS = [
    {"id": "shop_1", "type": "shop", "floor": 1, "description": "Shoes", "goal": False},
    {"id": "shop_2", "type": "restaurant", "floor": 3, "description": "Pizza", "goal": True},
]


def test_json_and_yaml_give_the_target_floor(tmp_path):
    (tmp_path / "shops.json").write_text(json.dumps(SHOPS))
    (tmp_path / "shops.yaml").write_text("shops:\n" + "".join(
        f"  - {{id: {s['id']}, type: {s['type']}, floor: {s['floor']}, "
        f"description: {s['description']}, goal: {str(s['goal']).lower()}}}\n" for s in SHOPS))
    for name in ("shops.json", "shops.yaml"):
        hub = DataHub.load(tmp_path / name)
        assert hub.target_floor() == 3
        assert hub.goal_shop().id == "shop_2"
        assert [s.id for s in hub.shops()] == ["shop_1", "shop_2"]


@pytest.mark.parametrize("change, message, key", [
    (lambda s: s[0].pop("floor"), "missing key", "[0]"),
    (lambda s: s[1].update(floor="three"), "expected int", "[1].floor"),
    (lambda s: s[1].update(floor=True), "expected int", "[1].floor"),
    (lambda s: s[0].update(goal=True), "exactly one shop", None),
    (lambda s: s[1].update(goal=False), "exactly one shop", None),
    (lambda s: s[0].update(colour="red"), "unknown key", "[0].colour"),
    (lambda s: s[1].update(id="shop_1"), "duplicate shop id", "shops[1].id"),
])
def test_bad_shop_lists_name_the_entry(change, message, key):
    shops = [dict(s) for s in SHOPS]
    change(shops)
    with pytest.raises(ConfigError, match=message) as info:
        DataHub.from_data(shops, "shops.json")
    assert info.value.file == "shops.json"
    if key:
        assert info.value.key == key


def test_bad_files(tmp_path):
    bad = tmp_path / "shops.json"
    bad.write_text("[{\"id\": ")
    with pytest.raises(ConfigError, match="invalid JSON") as info:
        DataHub.load(bad)
    assert info.value.line == 1
    with pytest.raises(ConfigError, match="expected .json"):
        DataHub.load(tmp_path / "shops.txt")
    with pytest.raises(ConfigError, match="shop list not found"):
        DataHub.load(tmp_path / "missing.json")
    hub = DataHub.from_data(SHOPS)
    with pytest.raises(ConfigError, match="did you mean 'shop_"):
        hub.shop("shop_3")
