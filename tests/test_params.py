"""Parameter blocks and the registry: layout, selections, units, param files, bad input."""
import numpy as np
import pytest

from oll.params import ParamBlock, ParamError, Registry, read_param_file


def make_registry():
    walk = ParamBlock("walk", ("step", "height", "phase"), [50.0, 175.0, 0.38],
                      [0.0, 100.0, 0.05], [200.0, 300.0, 1.0], [10.0, 5.0, 0.02])
    kick = ParamBlock.uniform("kick", 4, default=0.5, lower=-2, upper=2, scale=0.25)
    return Registry([walk, kick])


def test_layout_and_views():
    reg = make_registry()
    assert reg.size == 7
    assert reg.names[:3] == ("walk.step", "walk.height", "walk.phase")
    assert reg.block_slice("kick") == slice(3, 7)
    view = reg.view(reg.defaults, "walk")
    assert view["height"] == 175.0 and set(view) == {"step", "height", "phase"}
    assert list(reg.indices(["kick[1:3]", "walk.phase"])) == [2, 4, 5]
    assert list(reg.indices("kick.p*")) == [3, 4, 5, 6]
    assert reg.mask("walk").sum() == 3


def test_near_bounds_names_values_within_the_margin_of_an_end():
    reg = make_registry()
    idx = reg.indices(["walk", "kick[0:2]"])
    # walk.step at 195 of [0, 200] is within 5 % (10) of the top; walk.height 105 of
    # [100, 300] within 10 of the bottom; phase 0.5 and kick 0.0 are inside; kick -1.85 of
    # [-2, 2] within 0.2 of the bottom
    values = [195.0, 105.0, 0.5, 0.0, -1.85]
    assert reg.near_bounds(idx, values) == ["walk.step", "walk.height", "kick.p1"]
    assert reg.near_bounds(idx, values, margin=0.01) == []
    assert reg.near_bounds(idx, [100.0, 200.0, 0.5, 2.0, -2.0]) == ["kick.p0", "kick.p1"]


def test_embed_extract_and_units_roundtrip():
    reg = make_registry()
    idx = reg.indices(["walk.height", "kick[0:2]"])
    z = np.array([[1.0, -2.0, 0.5], [0.0, 0.0, 0.0]])
    vals = np.asarray(reg.to_units(z, idx, reg.defaults[idx]))
    np.testing.assert_allclose(vals[0], [180.0, 0.0, 0.625])
    full = np.asarray(reg.embed(reg.defaults, idx, vals))
    assert full.shape == (2, 7)
    np.testing.assert_allclose(reg.extract(full, idx), vals)
    np.testing.assert_allclose(np.delete(full[0], idx), np.delete(reg.defaults, idx))
    back = np.asarray(reg.from_units(vals, idx, reg.defaults[idx]))
    np.testing.assert_allclose(back, z, atol=1e-5)


def test_to_units_clips_into_bounds():
    reg = make_registry()
    idx = reg.indices("walk")
    vals = np.asarray(reg.to_units(np.array([1e6, -1e6, 1e6]), idx, reg.defaults[idx]))
    np.testing.assert_allclose(vals, [200.0, 100.0, 1.0])


def test_param_files_later_override_earlier(tmp_path):
    reg = make_registry()
    theta = reg.defaults.copy()
    theta[reg.index("walk.step")] = 77.5
    first = tmp_path / "a.txt"
    reg.write_param_file(first, theta, header="test")
    second = tmp_path / "b.txt"
    second.write_text("# override\nwalk.step\t88\nkick.p2\t-1.5\n")
    out = reg.read_param_files([first, second])
    assert out[reg.index("walk.step")] == 88.0
    assert out[reg.index("kick.p2")] == -1.5
    assert out[reg.index("walk.height")] == 175.0
    assert [n for n, _, _ in read_param_file(first)] == list(reg.names)


@pytest.mark.parametrize("text, msg", [
    ("walk.nope\t1\n", "unknown parameter 'walk.nope'"),
    ("walk.step\t1000\n", "outside its bounds"),
    ("walk.step\tabc\n", "is not a number"),
    ("walk.step\n", "expected 'name<TAB>value'"),
    ("walk.step\tnan\n", "not finite"),
])
def test_bad_param_files_raise_with_location(tmp_path, text, msg):
    reg = make_registry()
    f = tmp_path / "bad.txt"
    f.write_text("# header\n" + text)
    with pytest.raises(ParamError, match=msg) as e:
        reg.read_param_files(f)
    assert "bad.txt:2" in str(e.value)


def test_bad_blocks_and_registry_input():
    with pytest.raises(ParamError, match="duplicate block"):
        Registry([ParamBlock.uniform("a", 2), ParamBlock.uniform("a", 3)])
    with pytest.raises(ParamError, match="2 values for 3 parameters"):
        ParamBlock("a", ("x", "y", "z"), [0, 0], [-1] * 3, [1] * 3, [1] * 3)
    with pytest.raises(ParamError, match="outside its bounds"):
        ParamBlock("a", ("x",), [2.0], [-1.0], [1.0], [0.1])
    with pytest.raises(ParamError, match="duplicate parameter names"):
        ParamBlock.uniform("a", 2, prefix="p").__class__("a", ("x", "x"), [0, 0], [-1, -1],
                                                          [1, 1], [1, 1])
    reg = make_registry()
    with pytest.raises(ParamError, match="shape"):
        reg.check(np.zeros(3))
    with pytest.raises(ParamError, match="matches no block"):
        reg.indices("walkk")
    with pytest.raises(ParamError, match="unknown block"):
        reg.block_slice("nope")


def test_float32_bound_values_export_and_read_back(tmp_path):
    """The optimiser works in float32: a value clipped to the bound 0.05 comes back as
    0.0500000007 or 0.0499999989; exported files must still read back, and the error for a
    value really out of bounds names that parameter."""
    from oll.runner import in_bounds

    reg = make_registry()
    idx = reg.indices(["walk.height", "walk.phase"])
    vals = in_bounds(reg, idx, np.array([300.0, 0.05], np.float32))
    assert vals[0] == 300.0 and 0.05 <= vals[1] < 0.05 + 1e-8
    below = in_bounds(reg, idx, np.array([300.0, 0.05], np.float32) - np.array([0, 1e-9]))
    assert below[1] == 0.05  # float32 rounding under the bound is clipped, nothing else
    theta = reg.defaults.copy()
    theta[idx] = vals
    path = tmp_path / "p.txt"
    reg.write_param_file(str(path), theta, ["walk.phase", "walk.height"])
    np.testing.assert_array_equal(reg.read_param_files([str(path)])[idx], vals)
    with pytest.raises(ValueError, match="outside their bounds"):
        in_bounds(reg, idx, np.array([300.0, 0.04], np.float32))
    path.write_text("walk.height\t301\n")
    with pytest.raises(ParamError, match=r"p.txt:1: value of theta.walk.height = .*301"):
        reg.read_param_files([str(path)])
