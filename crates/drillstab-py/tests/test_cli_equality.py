"""The Python results equal the CLI's JSON for the same inputs.

Both call the same library code, so the numbers must agree to the last bits: the tolerance
REL = 1e-12 only allows for a different last digit (the CSV files of `chart` and
`simulate` print 9 significant digits, hence their own tolerance). Each table maps a
Python attribute to the CLI's key, new name first and the current name after it, so
these tests keep working when the JSON keys get their unit suffixes.
"""

import csv
import json
import math

import numpy as np
import pytest

import drillstab
from conftest import cli_json, pick, run_cli

REL = 1e-12


def same(a, b, rel=REL, abs_=0.0):
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, str) or isinstance(b, str) or isinstance(a, bool):
        return a == b
    if math.isnan(a) and math.isnan(b):
        return True
    return a == pytest.approx(b, rel=rel, abs=abs_)


def check(obj, cli_dict, table):
    for attr, keys in table.items():
        mine, theirs = getattr(obj, attr), pick(cli_dict, *keys)
        assert same(mine, theirs), f"{attr}: Python {mine!r} vs CLI {theirs!r} ({keys[-1]})"


STEADY = {
    "speed_rad_s": ("speed_rad_s",),
    "wob_N": ("wob_N", "wob"),
    "rop_m_s": ("rop_m_s", "v0"),
    "depth_of_cut_m": ("depth_of_cut_m", "depth_of_cut"),
    "delay_s": ("delay_s", "tau0"),
    "torque_N_m": ("torque_N_m", "torque"),
    "wob_bit_N": ("wob_bit_N", "wob_bit"),
}

POINT = {
    "stable": ("stable",),
    "growth_rate_1_s": ("growth_rate_1_s", "growth_rate"),
    "frequency_rad_s": ("frequency_rad_s", "frequency"),
    "mechanism": ("mechanism",),
    "motion": ("motion",),
    "axial_energy_share": ("axial_energy_share",),
    "newton_converged": ("newton_converged",),
    "steps_per_delay": ("steps_per_delay",),
    "route": ("route",),
}

WOB_LIMIT = {
    "speed_rad_s": ("speed_rad_s",),
    "wob_max_N": ("wob_max_N", "wob_max"),
    "status": ("status",),
    "frequency_rad_s": ("frequency_rad_s", "frequency"),
    "mechanism": ("mechanism",),
    "motion": ("motion",),
    "method": ("method",),
    "wob_ceiling_N": ("wob_ceiling_N", "wob_ceiling"),
}

THRESHOLD = {
    "speed_rad_s": ("speed_rad_s",),
    "mechanism": ("mechanism",),
    "frequency_rad_s": ("frequency_rad_s", "frequency"),
    "bit_bounce_rad_s": ("bit_bounce_rad_s",),
    "stick_slip_rad_s": ("stick_slip_rad_s",),
    "sdm_confirmed": ("sdm_confirmed",),
}


@pytest.mark.parametrize("speed,wob", [("120 rpm", "80 kN"), ("60 rpm", "18 klbf")])
def test_steady(cli, model, speed, wob):
    theirs = cli_json(cli, "steady", "--speed", speed, "--wob", wob)
    check(model.steady(speed, wob), theirs, STEADY)


@pytest.mark.parametrize(
    "speed,wob",
    [
        ("120 rpm", "80 kN"),  # stable
        ("60 rpm", "80 kN"),  # below the threshold speed: unstable
        ("200 rpm", "250 kN"),  # above W0_max: unstable
    ],
)
def test_point(cli, model, speed, wob):
    theirs = cli_json(cli, "point", "--speed", speed, "--wob", wob)
    v = model.point(speed, wob)
    check(v, theirs, POINT)
    root = pick(theirs, "rightmost_root_1_s", "rightmost_root")
    assert same(v.rightmost_root_1_s.real, root["re"]) and same(v.rightmost_root_1_s.imag, root["im"])
    ch = pick(theirs, "characteristic_root_1_s", "characteristic_root")
    assert (v.characteristic_root_1_s is None) == (ch is None)
    if ch is not None:
        assert same(v.characteristic_root_1_s.real, ch["re"])
        assert same(v.characteristic_root_1_s.imag, ch["im"])


def test_point_modal_route_with_overrides(cli, tmp_path):
    """--params FILE --set KEY=VALUE --route modal against Params.from_file + set."""
    path = tmp_path / "p.toml"
    base = drillstab.Params.default()
    base.set("rock.intrinsic_specific_energy", "70 MPa")
    path.write_text(base.to_toml())
    p = drillstab.Params.from_file(path)
    p.set("rock.wearflat_length", "2 mm")
    p.set("analysis.route", "modal")
    theirs = cli_json(
        cli, "point", "--params", str(path), "--set", "rock.wearflat_length=2 mm",
        "--route", "modal", "--speed", "150 rpm", "--wob", "60 kN",
    )
    v = drillstab.Model(p).point("150 rpm", "60 kN")
    assert v.route == "modal"
    check(v, theirs, POINT)


def test_wob_limit(cli, model):
    theirs = cli_json(cli, "wob-limit", "--speed", "60 rpm..240 rpm", "--points", "7")
    curve = model.wob_limit("60 rpm..240 rpm", points=7)
    assert len(curve) == len(theirs) == 7
    for mine, t in zip(curve, theirs):
        check(mine, t, WOB_LIMIT)
        if "sdm_wob_max" in t or "sdm_wob_max_N" in t:
            assert same(mine.sdm_wob_max_N, pick(t, "sdm_wob_max_N", "sdm_wob_max"))
    # the curve has limits and unstable-at-every-WOB speeds, so both branches are compared
    assert {"limit", "unstable-at-every-wob"} <= set(curve.status)


def test_wob_limit_no_confirm_and_ceiling(cli, model):
    theirs = cli_json(
        cli, "wob-limit", "--speed", "150 rpm", "--speed", "25 rad/s", "--ceiling", "120 kN",
        "--no-confirm",
    )
    curve = model.wob_limit(["150 rpm", 25.0], ceiling="120 kN", confirm=False)
    for mine, t in zip(curve, theirs, strict=True):
        check(mine, t, WOB_LIMIT)


def test_threshold(cli, model):
    theirs = cli_json(cli, "threshold")
    t = model.threshold()
    assert t is not None
    check(t, theirs, THRESHOLD)
    assert t.to_dict()["sdm_modes"] == theirs["sdm_modes"]


def test_chart(cli, model, tmp_path):
    run_cli(cli, "chart", "--coarse", "4", "--levels", "1", "--speed", "10 rpm..300 rpm",
            "--wob", "1 kN..300 kN", "--out", str(tmp_path))
    c = model.chart("10 rpm..300 rpm", "1 kN..300 kN", coarse=4, levels=1)
    with open(tmp_path / "points.csv") as f:
        rows = {(int(r["grid_i"]), int(r["grid_j"])): r for r in csv.DictReader(f)}
    assert len(rows) == len(c) == c.evaluations
    dominant = {"stable": "none", "unstable-axial": "axial", "unstable-torsional": "torsional",
                "no-drilling": "no-drilling"}
    for i, j, s, w, g, cls in zip(c.i, c.j, c.speed_rad_s, c.wob_N, c.growth_rate_1_s, c.node_class):
        r = rows[(int(i), int(j))]
        # points.csv prints numbers in shortest round-trip form: exact
        assert same(s, float(r["speed_rad_s"])) and same(w / 1e3, float(r["wob_kN"]))
        assert same(g, float(r["growth_rate_1_s"]))
        assert dominant[cls] == r["dominant"]
    boundary = json.loads((tmp_path / "boundary.json").read_text())["polylines"]
    assert len(boundary) == len(c.boundary)
    for mine, theirs in zip(c.boundary, boundary):
        np.testing.assert_allclose(mine[:, 0], theirs["speed_rad_s"], rtol=REL)
        np.testing.assert_allclose(mine[:, 1], pick(theirs, "wob_N"), rtol=REL)
    with open(tmp_path / "boundary_exact.csv") as f:
        exact = [(float(r["speed_rad_s"]), float(r["wob_max_kN"]) * 1e3) for r in csv.DictReader(f)]
    np.testing.assert_allclose(c.exact_boundary, np.array(exact), rtol=REL)


def test_simulate(cli, model, tmp_path):
    args = ("--speed", "60 rpm", "--wob", "100 kN", "--duration", "8 s", "--rows", "400",
            "--perturb", "0.5 rad/s")
    run_cli(cli, "simulate", *args, "--out", str(tmp_path), "--no-plots")
    r = model.simulate("60 rpm", "100 kN", "8 s", rows=400, perturb="0.5 rad/s")
    with open(tmp_path / "timeseries.csv") as f:
        table = list(csv.DictReader(f))
    n = len(table)
    assert n == len(r["t_s"])
    # timeseries.csv has 10 significant digits ({:.9e}): relative 1e-9 of the column's scale
    for col in ("t_s", "bit_speed_rad_s", "bit_axial_velocity_m_s", "depth_of_cut_m", "wob_bit_N",
                "torque_on_bit_N_m", "delay_s", "top_torque_N_m", "hook_load_N"):
        theirs = np.array([float(row[col]) if row[col] else np.nan for row in table])
        scale = np.nanmax(np.abs(theirs)) or 1.0
        np.testing.assert_allclose(r[col], theirs, rtol=0, atol=1e-9 * scale, err_msg=col)
    np.testing.assert_array_equal(r["stuck"], [row["stuck"] == "1" for row in table])
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("mean_rop_m_s", "stick_slip_severity", "axial_severity", "stuck_fraction",
                "off_bottom_fraction", "dominant_frequency_rad_s", "classification", "window_start_s"):
        assert same(r["summary"][key], summary[key]), key
    assert r["summary"]["steady_state"] == summary["steady_state"]
    assert r["summary"]["integration"] == summary["integration"]
    # the point is below the threshold speed: the run must leave steady drilling
    assert r["summary"]["classification"] != "steady"


# --- errors: the same message as the CLI (after the option / argument name) ---------------

def cli_error(cli, *args):
    r = run_cli(cli, *args, expect_ok=False)
    assert r.returncode == 2, r.stderr
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith("error: ")
    return line[len("error: "):]


def as_python(cli_message):
    """The CLI's message as Python gives it: "--max-step X: ..." -> "max_step X: ...";
    the message of a whole parameter set has no prefix ("--set: ...", "--params: ...")."""
    for prefix in ("--set: ", "--params: "):
        if cli_message.startswith(prefix):
            return cli_message[len(prefix):]
    if cli_message.startswith("--"):
        name, _, rest = cli_message[2:].partition(" ")
        return f"{name.replace('-', '_')} {rest}"
    return cli_message


@pytest.mark.parametrize(
    "speed,wob",
    [
        ("120 rps", "80 kN"),  # unknown unit
        ("120 Hz", "80 kN"),  # ambiguous unit
        ("2000 rpm", "80 kN"),  # outside the model's speed range
        ("120 rpm", "abc"),  # not a number
        ("120 rpm", "1 kN"),  # at or below the wearflat load (library message)
        ("120 rpm", "2 GN"),  # beyond 100 MN
        ("120 rpm", "900 kN"),  # above the string weight (library message)
    ],
)
def test_point_errors_have_the_cli_message(cli, model, speed, wob):
    theirs = cli_error(cli, "point", "--speed", speed, "--wob", wob)
    with pytest.raises(ValueError) as e:
        model.point(speed, wob)
    assert str(e.value) == as_python(theirs)


def test_parameter_errors_have_the_cli_message(cli, tmp_path):
    theirs = cli_error(cli, "point", "--speed", "1", "--wob", "1", "--set", "rock.nope=1")
    with pytest.raises(ValueError) as e:
        drillstab.Params.default().set("rock.nope", "1")
    assert str(e.value) == as_python(theirs)
    theirs = cli_error(cli, "point", "--speed", "1", "--wob", "1", "--set",
                       "rock.wearflat_length=-2 mm")
    with pytest.raises(ValueError) as e:
        drillstab.Params.default().set("rock.wearflat_length", "-2 mm")
    assert str(e.value) == as_python(theirs)
    bad = tmp_path / "bad.toml"
    bad.write_text("[rock]\nwearflat_length = \"2 parsecs\"\n")
    theirs = cli_error(cli, "point", "--speed", "1", "--wob", "1", "--params", str(bad))
    with pytest.raises(ValueError) as e:
        drillstab.Params.from_file(bad)
    assert str(e.value) == as_python(theirs)
