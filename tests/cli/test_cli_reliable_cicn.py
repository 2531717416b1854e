"""``rmp reliable-cicn --alpha``: at a map alpha the map's value (JSON as always: tests/cli/test_golden.py), between
map alphas the value interpolated linearly (as `reliable_cicn_at`) and said to be, outside them refused in one line."""

import json
import math

import pytest

from rmp.cli import main
from rmp.io.assets import map_for
from rmp.io.robot import PAPER_ROBOT
from rmp.maps.reliable_cicn import reliable_cicn_at, trade_off_of


def _run(capsys, *argv) -> tuple[dict, str]:
    assert main(["reliable-cicn", *argv, "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert main(["reliable-cicn", *argv]) == 0
    return obj, capsys.readouterr().out


@pytest.mark.parametrize("alpha, lo, hi", [("0.3", 15, 30), ("-20deg", -30, -15), ("1deg", 0, 15), ("-1e-3", -15, 0)])
def test_an_alpha_between_map_alphas_is_interpolated_and_says_so(capsys, alpha, lo, hi):
    fmap = map_for(PAPER_ROBOT)
    obj, text = _run(capsys, "--alpha", alpha)
    a = obj["alpha"]
    assert obj["interpolated"] is True and obj["reliable_cicn"] == pytest.approx(reliable_cicn_at(fmap, a), abs=1e-15)
    assert [round(math.degrees(k["alpha"])) for k in obj["between"]] == [lo, hi]
    assert [k["reliable_cicn"] for k in obj["between"]] == [
        trade_off_of(fmap, k["alpha"]).reliable_cicn for k in obj["between"]
    ]
    assert "c" not in obj and obj["robot"]["name"] == "paper 3RRR" and obj["cicn"] == fmap.cicn
    assert "interpolated (linear in alpha) between the map's alphas" in text and f"{lo:+.2f} deg" in text


@pytest.mark.parametrize("alpha", ["40deg", "-pi/2", "3", "-30.001deg"])
def test_an_alpha_outside_the_map_alphas_is_refused_naming_the_range(capsys, alpha):
    assert main(["reliable-cicn", "--alpha", alpha]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not in the map's range [-30, 30] deg" in err[0] and "interpolated" in err[0], err


@pytest.mark.parametrize("alpha", ["pi/6", "30deg", "-15deg", "0"])
def test_a_map_alpha_keeps_its_keys(capsys, alpha):
    obj, text = _run(capsys, "--alpha", alpha)
    assert set(obj) == {
        "alpha",
        "reliable_cicn",
        "criterion",
        "c",
        "usable_fraction",
        "mean_p_f",
        "objective",
        "cicn",
        "robot",
    }
    assert "usable workspace" in text and "interpolated" not in text
