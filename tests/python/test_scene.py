"""Scene: the engine's scene table from Python (keys, types, bounds, messages, the plan)."""
import subprocess

import pytest

import avalanche as av
from conftest import QUICK


def test_load_set_and_dicts():
    s = av.Scene.load(QUICK, set={"contact.mu": 0.2, "shear": {"strain_end": 0.5}})
    assert s["contact.mu"] == 0.2 and s["shear.strain_end"] == 0.5
    assert s["particles.n"] == 512 and s["analysis.spectrum"] is True
    assert s["output.path"] == "quick.h5"
    assert s.total_steps == 50000
    # Flat and nested dicts, and the round trips through both and through TOML, are one scene.
    assert av.Scene(s.to_dict()) == s
    assert av.Scene(s.to_dict(nested=True)) == s
    assert av.Scene.from_toml(s.toml()) == s
    assert s.set({"contact.mu": 0.1}) == av.Scene.load(QUICK, set={"shear.strain_end": 0.5})
    # Every double survives exactly (17 significant digits both ways).
    dt = 0.1 + 0.2
    assert av.Scene({"shear.dt": dt}).set({})["shear.dt"] == dt
    assert list(s) == s.keys() == [k["key"] for k in av.keys()]
    assert len(s) == len(av.keys()) and "contact.mu" in s and "contact.nu" not in s
    with pytest.raises(KeyError):
        s["contact.nu"]


def test_defaults_and_derived_constants_are_the_engine_s():
    s = av.Scene()
    for row in av.keys():
        assert s[row["key"]] == row["default"]
    d = s.derived
    assert d["k_n"] == d["eta_n"] == pytest.approx(0.0254515, rel=1e-5)  # restitution 0.7
    assert d["collision_time"] == pytest.approx(14.014, rel=1e-4)


def test_keys_and_plan_are_the_cli_s(avalanche_bin):
    run = lambda *a: subprocess.run([avalanche_bin, *a], check=True, capture_output=True,
                                    text=True).stdout
    assert av.Scene.load(QUICK).plan() == run("plan", QUICK)
    mu0 = av.Scene.load(QUICK, set={"contact.mu": 0})
    assert mu0.plan() == run("plan", QUICK, "--set", "contact.mu=0")
    assert ". tangential_force  [" not in mu0.plan()  # no such system (the data name stays)
    dynamic = av.Scene.load(QUICK, set={"contact.slide_direction": "velocity"})
    assert ". tangential_force  [" in dynamic.plan()  # a convention with its own projection
    listed = [line.split(" = ")[0] for line in run("keys").splitlines()]
    assert listed == [k["key"] for k in av.keys()]


@pytest.mark.parametrize("values, key, message", [
    ({"contact.muu": 0.2}, "contact.muu", "unknown key"),
    ({"contact": {"muu": 0.2}}, "contact.muu", "unknown key"),
    ({"contatc.mu": 0.2}, "contatc.mu", "unknown key"),
    ({"mu": 0.2}, "mu", "not a section.key"),
    ({"contact.mu": -1.0}, "contact.mu", "must be >= 0"),
    ({"contact.mu": "high"}, "contact.mu", "expected a number, got a string"),
    ({"particles.n": 2.0}, "particles.n", "expected an integer, got a float"),
    ({"particles.n": True}, "particles.n", "expected an integer, got a boolean"),
    ({"analysis.spectrum": 1}, "analysis.spectrum", "expected true or false"),
    ({"contact.mu": [0.1]}, "contact.mu", "got list"),
    ({"particles.phi": float("nan")}, "particles.phi", "finite"),
    ({"shear.dt": 10.0}, "shear.dt", "stability limit"),
    ({"packing.phi_start": 0.95}, "packing.phi_start", "below particles.phi"),
])
def test_a_bad_value_raises_a_value_error_naming_its_key(values, key, message):
    with pytest.raises(ValueError, match=message) as err:
        av.Scene.load(QUICK, set=values)
    assert isinstance(err.value, av.SceneError)
    assert err.value.key == key
    assert str(err.value).startswith(key + ": ")


def test_bad_files_and_arguments():
    with pytest.raises(FileNotFoundError, match="no such scene file") as err:
        av.Scene.load("/nonexistent/scene.toml")
    assert err.value.filename == "/nonexistent/scene.toml"
    with pytest.raises(av.SceneError, match="malformed TOML"):
        av.Scene.from_toml("[particles\nn = 3")
    with pytest.raises(av.SceneError, match=r"missing section \[shear\]"):
        av.Scene.from_toml("[particles]\n[contact]\n")
    with pytest.raises(TypeError, match="dict"):
        av.Scene.load(QUICK, set=["contact.mu=0.2"])
