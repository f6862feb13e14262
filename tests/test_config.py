"""Configuration validation: bad keys and values give a ConfigError naming the key.

Property-based (hypothesis): random bad input never runs and never raises anything
but ConfigError; the CLI turns it into exit code 2 with the key in the message.
"""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isph import config
from isph.cli import main

BASE = {"scene": "elliptical_drop"}
NUMERIC_POSITIVE = ["numerics.dx", "numerics.h_ratio", "numerics.t_end", "numerics.dt_safety",
                    "fluid.rho", "output.every", "geometry.radius"]


def test_defaults_resolve():
    cfg = config.resolve(BASE)
    assert cfg["numerics.dx"] > 0 and cfg["dim"] == 2 and cfg["gravity"] == [0.0, 0.0]


@settings(max_examples=60, deadline=None)
@given(key=st.text(alphabet="abcdefghijklmnopqrstuvwxyz_.", min_size=1, max_size=24))
def test_unknown_keys_rejected(key):
    known = set(config.CORE) | {"geometry.radius", "initial.strain_rate"}
    if key in known or any(k.startswith(key + ".") for k in known) or key.startswith(".") \
            or key.endswith(".") or ".." in key:
        return
    with pytest.raises(config.ConfigError) as e:
        config.resolve(BASE, {key: 1.0})
    assert key in str(e.value)


bad_numbers = st.one_of(st.just(float("nan")), st.just(float("inf")), st.just(-float("inf")),
                        st.floats(max_value=0.0, allow_nan=False), st.text(max_size=5),
                        st.booleans(), st.lists(st.floats(), max_size=2), st.none())


@settings(max_examples=150, deadline=None)
@given(key=st.sampled_from(NUMERIC_POSITIVE), value=bad_numbers)
def test_bad_values_rejected(key, value):
    with pytest.raises(config.ConfigError) as e:
        config.resolve(BASE, {key: value})
    assert key in str(e.value)


@settings(max_examples=40, deadline=None)
@given(theta=st.one_of(st.floats(min_value=180.0, max_value=1e6), st.floats(max_value=0.0),
                       st.just(math.nan)))
def test_contact_angle_out_of_range(theta):
    with pytest.raises(config.ConfigError, match="wall.contact_angle_deg"):
        config.resolve(BASE, {"wall.contact_angle_deg": theta})


@pytest.mark.parametrize("over,key", [
    ({"numerics.h_ratio": 0.6}, "numerics.h_ratio"),   # cannot fill a kernel
    ({"numerics.dx": -0.01}, "numerics.dx"),
    ({"fluid.sigma": -1.0}, "fluid.sigma"),
    ({"gravity": [0.0, -9.81, 0.0]}, "gravity"),
    ({"numerics.free_surface": "magic"}, "numerics.free_surface"),
    ({"dim": 3}, "dim"),  # elliptical drop is 2D only
    ({"scene": "nope"}, "scene"),
    ({"numerics.ppe_maxiter": 2.5}, "numerics.ppe_maxiter"),
    ({"wall.adhesion": "sticky"}, "wall.adhesion"),
    ({"initial.packing": "random"}, "initial.packing"),
])
def test_named_errors(over, key):
    with pytest.raises(config.ConfigError, match=key.replace(".", r"\.")):
        config.resolve(BASE, over)


def test_cli_config_error_exit_code(tmp_path, capsys):
    scene = tmp_path / "s.yaml"
    scene.write_text("scene: elliptical_drop\nnumerics:\n  dxx: 0.1\n")
    assert main(["run", str(scene), "-q"]) == 2
    assert "numerics.dxx" in capsys.readouterr().err
    assert main(["run", str(scene), "-q", "--set", "numerics.dx"]) == 2


def test_yaml_safe_loader(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text("scene: !!python/object/apply:os.system ['echo hacked']\n")
    with pytest.raises(config.ConfigError, match="YAML"):
        config.load(scene)


def test_exponent_floats_without_a_dot_are_numbers():
    """`--set numerics.dx=2e-6` (and `dx: 2e-6` in a scene file) is the float 2e-6, not
    the string '2e-6' (PyYAML's YAML 1.1 float rule wants a dot)."""
    over = config.parse_set(["numerics.dx=2e-6", "fluid.sigma=7E-2"])
    assert over == {"numerics.dx": 2e-6, "fluid.sigma": 0.07}
    cfg = config.resolve({"scene": "elliptical_drop"}, over)
    assert cfg["numerics.dx"] == 2e-6
