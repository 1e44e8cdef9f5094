"""The Python results equal the CLI's JSON for the same inputs.

Every `.to_dict()` is the library's output record (`drillstab::report::records`), the
`"result"` of the CLI's `--json` document, so the dicts are compared whole: the same keys
in the same order, the same types and values, numbers to the relative 1e-9 of the CLI's
rounding to 10 significant digits (`conftest.assert_same`). The attributes are the dict's
keys (test_api.py). The CSV files of `chart` and `simulate` have their own precision.
"""

import csv

import numpy as np
import pytest

import drillstab
from conftest import REL, assert_same, cli_json, run_cli


@pytest.mark.parametrize("speed,wob", [("120 rpm", "80 kN"), ("60 rpm", "18 klbf")])
def test_steady(cli, model, speed, wob):
    theirs = cli_json(cli, "steady", "--speed", speed, "--wob", wob)
    assert_same(model.steady(speed, wob).to_dict(), theirs)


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
    assert_same(v.to_dict(), theirs)
    root = theirs["rightmost_root"]
    assert v.rightmost_root == pytest.approx(complex(root["re_1_s"], root["im_rad_s"]), rel=REL)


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
    assert_same(v.to_dict(), theirs)


def check_curve(curve, theirs):
    """A `WobLimits` against the `"result"` of `wob-limit --json` (one curve)."""
    assert len(theirs["curves"]) == 1
    baseline = theirs["curves"][0]
    mine = curve.to_dict()
    assert_same(mine["wob_ceiling_N"], theirs["wob_ceiling_N"])
    for key in ("curve", "wearflat_force_N", "same_steady_state_drag_N_s_m", "limits"):
        assert_same(mine[key], baseline[key], key)
    assert len(curve) == len(baseline["limits"])
    for k, (one, row) in enumerate(zip(curve, baseline["limits"])):
        assert_same(one.to_dict(), row, f"limits[{k}]")


def test_wob_limit(cli, model):
    theirs = cli_json(cli, "wob-limit", "--speed", "60 rpm..240 rpm", "--points", "7")
    curve = model.wob_limit("60 rpm..240 rpm", points=7)
    assert len(curve) == 7
    check_curve(curve, theirs)
    # the curve has limits and unstable-at-every-WOB speeds, so both branches are compared
    assert {"limit", "unstable-at-every-wob"} <= set(curve.status)


def test_wob_limit_no_confirm_and_ceiling(cli, model):
    theirs = cli_json(
        cli, "wob-limit", "--speed", "150 rpm", "--speed", "25 rad/s", "--ceiling", "120 kN",
        "--no-confirm",
    )
    curve = model.wob_limit(["150 rpm", 25.0], ceiling="120 kN", confirm=False)
    check_curve(curve, theirs)


def test_wob_limit_other_top(cli):
    """A constant-velocity top: the WOB at the hook model's steady state, its own label."""
    p = drillstab.Params.default()
    p.set("model.top", "constant-velocity")
    theirs = cli_json(cli, "wob-limit", "--set", "model.top=constant-velocity", "--speed",
                      "150 rpm", "--no-confirm")
    curve = drillstab.Model(p).wob_limit("150 rpm", confirm=False)
    assert curve.same_steady_state_drag_N_s_m is not None
    check_curve(curve, theirs)


def test_threshold(cli, model):
    theirs = cli_json(cli, "threshold")
    t = model.threshold()
    assert t is not None
    assert_same(t.to_dict(), theirs)


def test_chart(cli, model, tmp_path):
    theirs = cli_json(cli, "chart", "--coarse", "4", "--levels", "1", "--speed",
                      "10 rpm..300 rpm", "--wob", "1 kN..300 kN", "--out", str(tmp_path))
    c = model.chart("10 rpm..300 rpm", "1 kN..300 kN", coarse=4, levels=1)
    assert_same(c.to_dict(), theirs)
    assert c.nodes == len(c) == c.evaluated_now
    # the arrays of the boundary and of the exact boundary are the dict's
    for line, mine in zip(theirs["boundary"], c.boundary):
        np.testing.assert_allclose(mine[:, 0], line["speed_rad_s"], rtol=REL)
        np.testing.assert_allclose(mine[:, 1], line["wob_N"], rtol=REL)
    exact = [(r["speed_rad_s"], r["wob_max_N"]) for r in theirs["exact_boundary"]]
    np.testing.assert_allclose(c.exact_boundary, np.array(exact), rtol=REL)
    # the nodes: points.csv
    with open(tmp_path / "points.csv") as f:
        rows = {(int(r["grid_i"]), int(r["grid_j"])): r for r in csv.DictReader(f)}
    assert len(rows) == len(c)
    dominant = {"stable": "none", "unstable-axial": "axial", "unstable-torsional": "torsional",
                "no-drilling": "no-drilling"}
    for i, j, s, w, g, cls in zip(c.i, c.j, c.speed_rad_s, c.wob_N, c.growth_rate_1_s, c.node_class):
        r = rows[(int(i), int(j))]
        # points.csv prints numbers in shortest round-trip form: exact
        assert s == pytest.approx(float(r["speed_rad_s"]), rel=1e-12)
        assert w / 1e3 == pytest.approx(float(r["wob_kN"]), rel=1e-12)
        theirs = float(r["growth_rate_1_s"] or "nan")  # NaN: no drilling
        assert (np.isnan(g) and np.isnan(theirs)) or g == pytest.approx(theirs, rel=1e-12)
        assert dominant[cls] == r["dominant"]


def test_simulate(cli, model, tmp_path):
    args = ("--speed", "60 rpm", "--wob", "100 kN", "--duration", "8 s", "--rows", "400",
            "--perturb", "0.5 rad/s")
    theirs = cli_json(cli, "simulate", *args, "--out", str(tmp_path), "--no-plots")
    r = model.simulate("60 rpm", "100 kN", "8 s", rows=400, perturb="0.5 rad/s")
    assert_same(r["summary"], theirs)
    with open(tmp_path / "timeseries.csv") as f:
        table = list(csv.DictReader(f))
    n = len(table)
    assert n == len(r["t_s"])
    # timeseries.csv has 10 significant digits ({:.9e}): relative 1e-9 of the column's scale
    for col in ("t_s", "bit_speed_rad_s", "bit_axial_velocity_m_s", "depth_of_cut_m", "wob_bit_N",
                "torque_on_bit_N_m", "delay_s", "top_torque_N_m", "hook_load_N"):
        values = np.array([float(row[col]) if row.get(col) else np.nan for row in table])
        scale = np.nanmax(np.abs(values)) if not np.all(np.isnan(values)) else 1.0
        np.testing.assert_allclose(r[col], values, rtol=0, atol=1e-9 * scale, err_msg=col)
    np.testing.assert_array_equal(r["stuck"], [row["stuck"] == "1" for row in table])
    # the point is below the threshold speed: the run must leave steady drilling
    assert r["summary"]["regime"] != "steady"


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


def test_map(cli, model, tmp_path):
    theirs = cli_json(cli, "map", "--speed", "100 rpm..140 rpm", "--wob", "60 kN..120 kN",
                      "--grid", "2x3", "--max-time", "60 s", "--out", str(tmp_path))
    m = model.map("100 rpm..140 rpm", "60 kN..120 kN", grid=(2, 3), max_time="60 s")
    assert_same(m.to_dict(), theirs)
    # the arrays are the dict's points, speed by speed in ascending WOB
    points = theirs["points"]
    assert m.class_code.shape == (2, 3) and len(m) == len(points) == 6
    np.testing.assert_allclose(m.speeds_rad_s, theirs["speeds_rad_s"], rtol=REL)
    np.testing.assert_allclose(m.wobs_N, theirs["wobs_N"], rtol=REL)
    assert [c for row in m.point_class for c in row] == [p["class"] for p in points]
    assert [m.class_names[k] for k in m.class_code.ravel()] == [p["class"] for p in points]
    np.testing.assert_allclose(m.growth_rate_1_s.ravel(), [p["growth_rate_1_s"] for p in points],
                               rtol=REL)
    for run in ("kick", "large"):
        theirs_s = [p[run]["stick_slip_severity"] for p in points]
        theirs_s = np.array([np.nan if s is None else s for s in theirs_s])
        np.testing.assert_allclose(getattr(m, f"{run}_stick_slip_severity").ravel(), theirs_s,
                                   rtol=REL)


@pytest.mark.parametrize("swept", ["wob", "speed"])
def test_sweep(cli, model, tmp_path, swept):
    speed, wob = ("120 rpm", "60 kN..200 kN") if swept == "wob" else ("80 rpm..160 rpm", "100 kN")
    theirs = cli_json(cli, "sweep", "--speed", speed, "--wob", wob, "--steps", "3",
                      "--max-time", "60 s", "--out", str(tmp_path))
    s = model.sweep(speed, wob, steps=3, max_time="60 s")
    assert_same(s.to_dict(), theirs)
    assert s.swept == swept and len(s) == len(theirs["runs"]) == 6
    assert s.direction == [r["direction"] for r in theirs["runs"]]
    assert s.regime == [r["run"]["regime"] for r in theirs["runs"]]
    assert s.end == [r["run"]["end"] for r in theirs["runs"]]
    np.testing.assert_allclose(s.run_wob_N, [r["wob_N"] for r in theirs["runs"]], rtol=REL)
    assert s.differing.shape == (len(theirs["differing"]), 2)


# (CLI arguments, the Python call): the same input refused with the same message, the
# option named as the Python argument
MAP = ["map", "--speed", "100 rpm..140 rpm", "--wob", "60 kN..120 kN", "--grid", "2x3",
       "--max-time", "60 s"]


def with_option(args, option, value):
    args = list(args)
    if option in args:
        args[args.index(option) + 1] = value
    else:
        args += [option, value]
    return args


@pytest.mark.parametrize(
    "option, value, python_arg, kwargs",
    [
        ("--grid", "0x3", "grid", {"grid": "0x3"}),
        ("--grid", "2x3x", "grid", {"grid": "2x3x"}),
        ("--grid", "200x200", "grid", {"grid": "200x200"}),  # over 16384 points
        ("--speed", "100 rpm..5000 rpm", "speeds", {"speeds": "100 rpm..5000 rpm"}),
        ("--wob", "1 kN..120 kN", "wobs", {"wobs": "1 kN..120 kN"}),  # the wearflat load
        ("--wob", "60 kN..900 kN", "wobs", {"wobs": "60 kN..900 kN"}),  # the string weight
        ("--max-time", "0 s", "max_time", {"max_time": "0 s"}),
        ("--max-time", "2e4 s", "max_time", {"max_time": "2e4 s"}),
        ("--kick", "0.6", "kick", {"kick": 0.6}),
        ("--kick", "0", "kick", {"kick": 0.0}),
        ("--points-per-period", "4", "points_per_period", {"points_per_period": 4.0}),
    ],
)
def test_map_errors_have_the_cli_message(cli, model, tmp_path, option, value, python_arg, kwargs):
    theirs = cli_error(cli, *with_option(MAP, option, value), "--out", str(tmp_path))
    args = {"speeds": "100 rpm..140 rpm", "wobs": "60 kN..120 kN", "grid": (2, 3),
            "max_time": "60 s", **kwargs}
    with pytest.raises(ValueError) as e:
        model.map(**args)
    # "--speed X: ..." -> "speeds X: ..."
    assert theirs.startswith(option + " ")
    assert str(e.value) == python_arg + theirs[len(option):]


def test_map_grid_as_a_pair(model):
    with pytest.raises(ValueError) as e:
        model.map(grid=(0, 3))
    assert str(e.value) == ('grid (0, 3): expected SPEEDSxWOBS with each count in 1..=256 and '
                            'at most 16384 points, e.g. "16x12"')
    with pytest.raises(TypeError):
        model.map(grid=(2, 3, 4))


SWEEP = ["sweep", "--speed", "120 rpm", "--wob", "60 kN..200 kN", "--steps", "3",
         "--max-time", "60 s"]


@pytest.mark.parametrize(
    "option, value, python_arg, kwargs",
    [
        ("--steps", "1", "steps", {"steps": 1}),
        ("--steps", "201", "steps", {"steps": 201}),
        ("--wob", "1 kN..200 kN", "wob", {"wob": "1 kN..200 kN"}),  # the wearflat load
        ("--wob", "60 kN..900 kN", "wob", {"wob": "60 kN..900 kN"}),  # the string weight
        ("--speed", "2000 rpm", "speed", {"speed": "2000 rpm"}),
        ("--kick", "0.7", "kick", {"kick": 0.7}),
        ("--max-time", "-1 s", "max_time", {"max_time": "-1 s"}),
        ("--points-per-period", "300", "points_per_period", {"points_per_period": 300.0}),
    ],
)
def test_sweep_errors_have_the_cli_message(cli, model, tmp_path, option, value, python_arg,
                                           kwargs):
    theirs = cli_error(cli, *with_option(SWEEP, option, value), "--out", str(tmp_path))
    args = {"speed": "120 rpm", "wob": "60 kN..200 kN", "steps": 3, "max_time": "60 s",
            **kwargs}
    with pytest.raises(ValueError) as e:
        model.sweep(**args)
    assert theirs.startswith(option + " ")
    assert str(e.value) == python_arg + theirs[len(option):]


def test_sweep_needs_exactly_one_range(model):
    for speed, wob in [("120 rpm", "80 kN"), ("60 rpm..120 rpm", "50 kN..100 kN")]:
        with pytest.raises(ValueError, match="exactly one of them must be a range"):
            model.sweep(speed, wob)
