"""The simulator's list parameters (p3dx_sokoban/sim/build.py): faults given as text on the
command line or in a launch file; a malformed entry is an error naming it."""
import pytest

from p3dx_sokoban.sim.build import box_offsets, param_list, stuck_boxes


def test_a_list_is_commas_or_spaces_or_a_list():
    assert param_list("pos-5-4, pos-6-4 pos-7-4") == ["pos-5-4", "pos-6-4", "pos-7-4"]
    assert param_list("") == [] and param_list(None) == []
    assert param_list(["a", "b"]) == ["a", "b"]


def test_box_offsets():
    assert box_offsets("stone-01:-0.05:0,big-01:0:0.03") == {"stone-01": (-0.05, 0.0),
                                                            "big-01": (0.0, 0.03)}
    assert box_offsets("") == {}


@pytest.mark.parametrize("text", ["stone-01:0.05", "stone-01:a:0", "stone-01:0:0:1"])
def test_a_bad_box_offset_names_the_entry(text):
    with pytest.raises(ValueError) as info:
        box_offsets(text)
    assert "'%s' is not BOX:DX:DY" % text in str(info.value)


def test_stuck_boxes():
    assert stuck_boxes("stone-01, big-01:3") == {"stone-01": 1, "big-01": 3}
    with pytest.raises(ValueError, match="'stone-01:x' is not BOX or BOX:COUNT"):
        stuck_boxes("stone-01:x")
