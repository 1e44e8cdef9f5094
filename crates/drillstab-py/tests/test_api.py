"""The Python API itself: types, NumPy shapes and dtypes, error classes, parameter
round trips, and that long work releases the GIL."""

import copy
import math
import threading
import time
import warnings

import numpy as np
import pytest

import drillstab
from conftest import run_cli


def test_params_round_trip_and_set():
    p = drillstab.Params()
    assert p == drillstab.Params.default()
    assert drillstab.Params.from_toml(p.to_toml()) == p
    q = p.copy()
    q.set("rock.wearflat_length", "2 mm")
    assert q != p
    assert q.to_dict()["rock"]["wearflat_length"] == pytest.approx(2e-3, rel=1e-15)
    # numbers are SI, bools and strings as in a file
    q.set("rock.wearflat_length", 0.0015)
    assert q.to_dict()["rock"]["wearflat_length"] == 0.0015
    q.set("model.velocity_weakening", False)
    assert q.to_dict()["model"]["velocity_weakening"] is False
    # a refused value leaves the set unchanged
    before = q.copy()
    with pytest.raises(ValueError, match="wearflat_length"):
        q.set("rock.wearflat_length", "3 furlongs")
    assert q == before
    assert copy.deepcopy(q) == q
    with pytest.raises(TypeError):
        q.set("rock.wearflat_length", [1, 2])


def test_params_from_file(tmp_path):
    path = tmp_path / "set.toml"
    p = drillstab.Params.default()
    p.set("model.top", "constant-velocity")
    path.write_text(p.to_toml())
    assert drillstab.Params.from_file(path) == p
    assert drillstab.Params.from_file(str(path)) == p
    (tmp_path / "set.json").write_text(p.to_json())
    assert drillstab.Params.from_file(tmp_path / "set.json") == p
    with pytest.raises(ValueError, match="unknown file type"):
        drillstab.Params.from_file(tmp_path / "set.yaml")


def test_steady_matches_the_steady_state_formulas(model):
    """Independent of the CLI: d0 = 2πV0/Ω, τ0 = 2π/(NΩ), V0 ∝ W0 − W_f (c_r = 0)."""
    blades = drillstab.Params.default().to_dict()["bit"]["blades"]
    s = model.steady("120 rpm", "80 kN")
    omega = 120 * 2 * math.pi / 60
    assert s.speed_rad_s == pytest.approx(omega, rel=1e-15)
    assert s.wob_N == 80e3
    assert s.depth_of_cut_m == pytest.approx(2 * math.pi * s.rop_m_s / omega, rel=1e-12)
    assert s.delay_s == pytest.approx(2 * math.pi / (blades * omega), rel=1e-12)
    s2 = model.steady(omega, 140e3)
    w_f = model.wearflat_force_N
    assert s2.rop_m_s / s.rop_m_s == pytest.approx((140e3 - w_f) / (80e3 - w_f), rel=1e-12)
    assert set(s.to_dict()) >= {"speed_rad_s", "wob_N", "rop_m_s", "depth_of_cut_m", "delay_s",
                                "torque_N_m", "wob_bit_N"}


def test_point_result(model):
    v = model.point(12.566370614359172, 80e3)  # numbers are SI
    assert v.stable is True and v.mechanism is None
    assert isinstance(v.rightmost_root, complex)
    assert v.growth_rate_1_s == pytest.approx(v.rightmost_root.real, rel=1e-3)
    assert isinstance(v.steady, drillstab.SteadyState)
    assert v.steady.wob_N == v.wob_N == 80e3 and v.route == model.route
    d = v.to_dict()
    assert d["stable"] is True
    assert d["rightmost_root"] == {"re_1_s": v.rightmost_root.real, "im_rad_s": v.rightmost_root.imag}
    u = model.point("60 rpm", "80 kN")
    assert u.stable is False and u.mechanism in ("bit-bounce", "stick-slip")
    assert u.growth_rate_1_s > 0


def test_wob_limit_arrays(model):
    speeds = np.linspace(8.0, 25.0, 5)
    curve = model.wob_limit(speeds)
    assert len(curve) == 5
    for name in ("speed_rad_s", "wob_max_N", "depth_of_cut_m", "frequency_rad_s", "sdm_wob_max_N"):
        a = getattr(curve, name)
        assert isinstance(a, np.ndarray) and a.shape == (5,) and a.dtype == np.float64, name
    np.testing.assert_array_equal(curve.speed_rad_s, speeds)
    assert all(isinstance(s, str) for s in curve.status)
    # NaN exactly where there is no limit
    no_limit = np.array([s != "limit" for s in curve.status])
    np.testing.assert_array_equal(np.isnan(curve.wob_max_N), no_limit)
    assert curve[-1].speed_rad_s == speeds[-1] and curve[0].status == curve.status[0]
    assert [l.speed_rad_s for l in curve] == list(speeds)
    with pytest.raises(IndexError):
        curve[5]
    d = curve.to_dict()
    assert len(d["limits"]) == 5 and d["wob_ceiling_N"] == model.wob_ceiling_N
    # one speed alone, and the result does not depend on how the speeds are given
    one = model.wob_limit("25 rad/s")
    assert one.wob_max_N[0] == curve.wob_max_N[-1]


def test_threshold_result(model):
    t = model.threshold()
    assert isinstance(t, drillstab.Threshold)
    assert t.mechanism in ("bit-bounce", "stick-slip")
    assert t.speed_rad_s == max(x for x in (t.bit_bounce_speed_rad_s, t.stick_slip_speed_rad_s) if x)
    # just below the threshold drilling is unstable at every WOB, above it there is a limit
    curve = model.wob_limit([0.9 * t.speed_rad_s, 1.1 * t.speed_rad_s], confirm=False)
    assert curve.status == ["unstable-at-every-wob", "limit"]
    # the default set has no stability window below its threshold
    windows = t.stable_windows_rad_s
    assert windows and abs(windows[0][0] - t.speed_rad_s) < 1e-6 * t.speed_rad_s
    assert t.to_dict()["windows"]["stable"][0]["from_rad_s"] == windows[0][0]


def test_chart_arrays(model):
    c = model.chart(("60 rpm", "240 rpm"), "30 kN..250 kN", coarse=4, levels=1)
    n = len(c)
    assert n == c.nodes == c.evaluated_now and n <= c.finest_nodes_per_axis ** 2
    assert (c.coarse_cells, c.levels, c.finest_nodes_per_axis) == (4, 1, 9)
    for name in ("speed_rad_s", "wob_N", "growth_rate_1_s", "frequency_rad_s"):
        a = getattr(c, name)
        assert a.shape == (n,) and a.dtype == np.float64, name
    assert c.i.dtype == np.int64 and c.j.shape == (n,)
    assert set(c.node_class) <= {"stable", "unstable-axial", "unstable-torsional", "no-drilling"}
    assert c.boundary and all(b.ndim == 2 and b.shape[1] == 2 for b in c.boundary)
    assert c.exact_boundary.shape[1] == 2 and c.exact_boundary.dtype == np.float64
    lo, hi = c.speed_range_rad_s
    assert lo == pytest.approx(2 * math.pi, rel=1e-15) and hi == pytest.approx(8 * math.pi, rel=1e-15)
    assert c.to_dict()["nodes"] == n


def test_map_arrays(model):
    m = model.map(("100 rpm", "140 rpm"), "60 kN..120 kN", grid="2x3", max_time=60.0)
    assert len(m) == 6 and m.speeds_rad_s.shape == (2,) and m.wobs_N.shape == (3,)
    assert m.wob_max_N.shape == (2,) and m.wob_max_N.dtype == np.float64
    for name in ("growth_rate_1_s", "kick_stick_slip_severity", "large_stick_slip_severity"):
        a = getattr(m, name)
        assert a.shape == (2, 3) and a.dtype == np.float64, name
    assert m.class_code.shape == (2, 3) and m.class_code.dtype == np.int64
    assert m.linear_stable.shape == (2, 3) and m.linear_stable.dtype == np.bool_
    assert m.class_names == ("stable", "bistable", "unstable", "undecided")
    assert len(m.point_class) == 2 and all(len(row) == 3 for row in m.point_class)
    assert sum(m.classes.values()) == 6
    assert (m.max_time_s, m.kick_fraction, m.points_per_period) == (60.0, 0.01, 40.0)
    d = m.to_dict()
    for key in ("max_time_s", "kick_fraction", "points_per_period", "classes"):
        assert getattr(m, key) == d[key], key
    for key in ("speeds_rad_s", "wobs_N"):
        assert tuple(getattr(m, key)) == tuple(d[key]), key


def test_sweep_arrays(model):
    s = model.sweep(("80 rpm", "160 rpm"), 100e3, steps=3, max_time="60 s")
    assert len(s) == 6 and s.swept == "speed" and s.speed_rad_s is None and s.wob_N == 100e3
    for name in ("run_speed_rad_s", "run_wob_N", "growth_rate_1_s", "stick_slip_severity",
                 "mean_rop_m_h"):
        a = getattr(s, name)
        assert a.shape == (6,) and a.dtype == np.float64, name
    assert s.linear_stable.dtype == np.bool_ and s.wob_max_N is None
    assert s.direction == ["up"] * 3 + ["down"] * 3
    assert np.all(np.diff(s.run_speed_rad_s[:3]) > 0)
    assert s.differing.ndim == 2 and s.linear_changes.ndim == 2
    d = s.to_dict()
    for key in ("swept", "speed_rad_s", "wob_N", "max_time_s", "wob_max_N"):
        assert getattr(s, key) == d[key], key


def test_simulate_arrays(model):
    r = model.simulate("120 rpm", "80 kN", 2.0, rows=300)
    n = len(r["t_s"])
    assert 250 <= n <= 350
    floats = ("t_s", "bit_speed_rad_s", "bit_axial_velocity_m_s", "depth_of_cut_m", "wob_bit_N",
              "torque_on_bit_N_m", "delay_s", "bit_axial_deviation_m", "bit_angle_deviation_rad",
              "top_torque_N_m", "hook_load_N")
    for k in floats:
        assert r[k].shape == (n,) and r[k].dtype == np.float64, k
    for k in ("stuck", "off_bottom"):
        assert r[k].shape == (n,) and r[k].dtype == np.bool_, k
    assert np.all(np.diff(r["t_s"]) > 0) and r["t_s"][-1] == pytest.approx(2.0)
    assert r["summary"]["regime"] == "steady"
    assert r["summary"]["steady"]["rop_m_s"] == model.steady("120 rpm", "80 kN").rop_m_s


def test_attributes_are_the_dict_keys(model):
    """Every key of `.to_dict()` is an attribute of the same name and value (roots are
    complex numbers, the chart's ranges tuples, its polylines arrays)."""
    curve = model.wob_limit(["60 rpm", "150 rpm"])
    chart = model.chart("60 rpm..240 rpm", "30 kN..250 kN", coarse=2, levels=0)
    for result in (model.steady("120 rpm", "80 kN"), model.point("60 rpm", "80 kN"),
                   model.point("120 rpm", "80 kN"), curve[0], curve[1], model.threshold(),
                   chart):
        for key, value in result.to_dict().items():
            if key == "found":  # Model.threshold() returns None when there is none
                assert value is True
                continue
            attr = getattr(result, key)
            if isinstance(value, dict) and set(value) == {"re_1_s", "im_rad_s"}:
                assert attr == complex(value["re_1_s"], value["im_rad_s"]), key
            elif key in ("boundary", "exact_boundary"):
                assert len(attr) == len(value), key
            elif isinstance(value, list):
                assert tuple(attr) == tuple(value), key
            else:
                assert attr == value, key
    d = curve.to_dict()
    for key in ("wob_ceiling_N", "curve", "wearflat_force_N", "same_steady_state_drag_N_s_m"):
        assert getattr(curve, key) == d[key], key
    assert curve.curve == "baseline (hook load)"


@pytest.mark.parametrize(
    "call",
    [
        lambda m: m.point("120 rpm", "1 kN"),  # below the wearflat load
        lambda m: m.point(-3.0, 80e3),  # negative speed
        lambda m: m.point(float("nan"), 80e3),
        lambda m: m.steady("120 rpm", "80 kPa"),  # wrong dimension
        lambda m: m.wob_limit([]),
        lambda m: m.wob_limit("10 rpm..300 rpm", points=1),
        lambda m: m.wob_limit(np.linspace(1, 20, 3000)),  # more than 2000 speeds
        lambda m: m.wob_limit("150 rpm", ceiling="1 kN"),
        lambda m: m.chart("300 rpm..10 rpm"),
        lambda m: m.chart(coarse=1),
        lambda m: m.chart(levels=-1),
        lambda m: m.chart(coarse=256, levels=8),  # over the memory budget
        lambda m: m.chart(wob_range="1 kN..1000 kN"),  # above the string weight
        lambda m: m.simulate("120 rpm", "80 kN", "0 s"),
        lambda m: m.simulate("120 rpm", "80 kN", 1.0, window=0.0),
        lambda m: m.simulate("120 rpm", "80 kN", 1.0, rows=-1),
        lambda m: m.simulate("120 rpm", "80 kN", 1.0, max_step="-1 ms"),
        lambda m: m.simulate("120 rpm", "80 kN", "1e5 s", max_step="1 us"),  # too many steps
        lambda m: m.map(grid=(300, 2)),
        lambda m: m.map(grid=(-1, 2)),
        lambda m: m.map("140 rpm..100 rpm"),
        lambda m: m.map(kick=float("nan")),
        lambda m: m.sweep("120 rpm", "60 kN..200 kN", steps=-3),
        lambda m: m.sweep("120 rpm", ("200 kN", "60 kN")),
        lambda m: m.sweep("120 rpm", "80 kN"),  # no range
    ],
)
def test_bad_input_raises_value_error(model, call):
    with pytest.raises(ValueError):
        call(model)


@pytest.mark.parametrize(
    "call",
    [
        lambda m: m.point(True, 80e3),
        lambda m: m.point([1, 2], 80e3),
        lambda m: m.point("120 rpm", None),
        lambda m: m.chart(speed_range=5.0),
        lambda m: m.map(grid="2x3", max_time=[1]),
        lambda m: m.map(grid=2),
        lambda m: m.sweep(None, "60 kN..200 kN"),
    ],
)
def test_wrong_type_raises_type_error(model, call):
    with pytest.raises(TypeError):
        call(model)


def test_model_refuses_a_set_it_cannot_use():
    p = drillstab.Params.default()
    p.set("model.regenerative", False)  # the exact route needs the regenerative model
    with pytest.raises(ValueError, match="route \"exact\""):
        drillstab.Model(p)
    p.set("analysis.route", "modal")
    assert drillstab.Model(p).route == "modal"


def test_failed_computation_raises_runtime_error_with_the_cli_message(cli):
    """An SDM map too large to certify is a failure of the computation (CLI exit 1)."""
    r = run_cli(cli, "point", "--speed", "120 rpm", "--wob", "80 kN", "--set",
                "analysis.steps_per_delay=100000", expect_ok=False)
    assert r.returncode == 1
    p = drillstab.Params.default()
    p.set("analysis.steps_per_delay", 100000)
    with pytest.raises(RuntimeError) as e:
        drillstab.Model(p).point("120 rpm", "80 kN")
    assert "error: " + str(e.value) == r.stderr.strip().splitlines()[-1]


def test_long_work_releases_the_gil(model):
    """While a sweep runs in another thread, this thread keeps running Python code."""
    done = threading.Event()
    result = {}

    def work():
        # (enough speeds for ~0.5 s of work: the certified W0_max takes ~2.5 ms a speed)
        result["curve"] = model.wob_limit(np.linspace(10.5, 30.0, 200))
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.002)
    t.join()
    elapsed = time.perf_counter() - start
    assert len(result["curve"]) == 200
    # with the GIL held the loop above would be stuck for the whole sweep
    assert elapsed > 0.05 and ticks >= 0.5 * elapsed / 0.004, (ticks, elapsed)


def test_warnings_become_user_warnings(cli):
    p = drillstab.Params.default()
    first = p.to_dict()["string"]["section"][0]["name"]
    setting = f"string.section.2.name={first}"
    with pytest.warns(UserWarning) as caught:
        p.set(*setting.split("="))
    r = run_cli(cli, "steady", "--speed", "120 rpm", "--wob", "80 kN", "--set", setting)
    assert [f"warning: --set: {w.message}" for w in caught] == r.stderr.strip().splitlines()
    assert "used twice" in str(caught[0].message)


def test_pickle_round_trip(model):
    import pickle

    p = drillstab.Params.default()
    p.set("rock.wearflat_length", "1.7 mm")
    q = pickle.loads(pickle.dumps(p))
    assert q == p
    m = pickle.loads(pickle.dumps(drillstab.Model(p)))
    assert m.params == p
    assert m.point("120 rpm", "80 kN").growth_rate_1_s == drillstab.Model(p).point("120 rpm", "80 kN").growth_rate_1_s
    assert drillstab.Params.__hash__ is None  # mutable: not hashable


def _seconds_to_stop(call, timeout):
    """Runs ``m.<call>`` on the default model in a child interpreter, sends SIGINT a second
    after it starts and returns how long the child took to report KeyboardInterrupt."""
    import signal
    import subprocess
    import sys

    script = (
        "import drillstab, time\n"
        "m = drillstab.Model()\n"
        "print('ready', flush=True)\n"
        "try:\n"
        f"    m.{call}\n"
        "    print('finished')\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=timeout)
    waited = time.perf_counter() - sent
    assert out.strip() == "interrupted"
    return waited


def test_ctrl_c_stops_a_chart():
    """SIGINT during a long chart raises KeyboardInterrupt within a second or so."""
    waited = _seconds_to_stop("chart(coarse=32, levels=4)", timeout=60)
    # a node takes milliseconds; the batch in flight is finished first
    print(f"\nchart stopped {waited:.2f} s after SIGINT")
    assert waited < 10, waited


def test_ctrl_c_stops_a_map():
    """SIGINT during a long map raises KeyboardInterrupt once the speeds in flight end."""
    waited = _seconds_to_stop("map(grid=(200, 2), max_time='60 s')", timeout=120)
    print(f"\nmap stopped {waited:.2f} s after SIGINT")
    assert waited < 20, waited


def test_ctrl_c_stops_a_sweep():
    """SIGINT during a long sweep raises KeyboardInterrupt once the run in flight ends."""
    waited = _seconds_to_stop("sweep('200 rpm', '25 kN..300 kN', steps=200)", timeout=120)
    print(f"\nsweep stopped {waited:.2f} s after SIGINT")
    assert waited < 20, waited


def test_memory_budget(model):
    assert drillstab.max_memory() == 2 << 30
    with pytest.raises(ValueError, match="needs about"):
        model.chart(coarse=256, levels=8)
    try:
        drillstab.set_max_memory(1 << 20)
        with pytest.raises(ValueError, match="memory budget"):
            model.chart(coarse=64, levels=3)
    finally:
        drillstab.set_max_memory(2 << 30)
    with pytest.raises(ValueError):
        drillstab.set_max_memory(0)


def test_a_run_continues_from_the_end_state_of_another(model):
    """A bistable point of the default set (162.86 rpm, 135 kN): the stuck-bit run's state at
    300 kN, continued at 135 kN, stays in large oscillation; the kick decays (as
    `simulate --start stuck-bit` and `simulate --from` on the command line)."""
    first = model.simulate("162.86 rpm", "300 kN", "40 s", rows=100, start="stuck-bit")
    assert first["summary"]["integration"]["start"] == "stuck-bit"
    cont = model.simulate("162.86 rpm", "135 kN", "40 s", rows=100, from_state=first["end_state"])
    assert cont["summary"]["integration"]["start"] == "from-state"
    kicked = model.simulate("162.86 rpm", "135 kN", "40 s", rows=100)
    assert cont["summary"]["stick_slip_severity"] > 0.3
    assert kicked["summary"]["regime"] == "steady"
    with pytest.raises(ValueError, match="from_state"):
        model.simulate("150 rpm", "100 kN", from_state='{"rotary_speed": 1}')
    with pytest.raises(ValueError, match="start"):
        model.simulate("150 rpm", "100 kN", start="sideways")


@pytest.mark.parametrize("call, arg", [
    (lambda m: m.wob_limit("10 rpm..300 rpm", points=10**30), "points"),
    (lambda m: m.chart(coarse=10**30), "coarse"),
    (lambda m: m.chart(levels=-10**30), "levels"),
    (lambda m: m.simulate("120 rpm", "80 kN", rows=10**30), "rows"),
    (lambda m: m.sweep("120 rpm", "60 kN..120 kN", steps=10**30), "steps"),
])
def test_huge_counts_are_value_errors_naming_the_argument(model, call, arg):
    # a count beyond 64 bits is the caller's error like any out-of-range count (the
    # task layer's ValueError naming the argument), not pyo3's OverflowError
    with pytest.raises(ValueError, match=f"^{arg} "):
        call(model)


def test_huge_memory_budget_is_a_value_error():
    with pytest.raises(ValueError, match="max_memory"):
        drillstab.set_max_memory(2**70)


def test_plausibility_flags(model):
    """150 rpm / 250 kN on the default set (526 m/h at 58.5 mm/rev, 6.6 klbf/in) is beyond
    field practice; 120 rpm / 80 kN is not (docs/outputs.md#plausibility-flags)."""
    s = model.steady("150 rpm", "250 kN")
    kinds = [f["kind"] for f in s.plausibility]
    assert kinds == ["depth-of-cut", "rop", "wob-per-diameter", "wob-above-bha-weight"]
    rop = s.plausibility[1]
    assert rop["rop_m_h"] == pytest.approx(526.204, abs=1e-3)
    assert rop["usual_max_m_h"] == pytest.approx(150.0, rel=1e-12)
    assert "526 m/h" in rop["message"]
    assert s.to_dict()["plausibility"] == s.plausibility
    v = model.point("150 rpm", "250 kN")
    assert [f["kind"] for f in v.plausibility] == kinds
    assert v.steady.plausibility == v.plausibility
    assert model.steady("120 rpm", "80 kN").plausibility == []
    assert model.point("120 rpm", "80 kN").to_dict()["plausibility"] == []


def test_top_drive_keys_and_their_errors():
    """The top drive is a parameter table: set it like any key; a soft top damps the
    stick-slip mode (the exact route's rightmost root moves left); bad values are
    ValueErrors naming the key, the value and what is accepted."""
    p = drillstab.Params()
    ideal = drillstab.Model(p).point("120 rpm", "80 kN")
    p.set("top_drive.controller", "z-torque")
    soft = drillstab.Model(p).point("120 rpm", "80 kN")
    assert soft.exact["rightmost_roots"][0]["re_1_s"] < ideal.exact["rightmost_roots"][0]["re_1_s"]
    with pytest.raises(ValueError, match=r"top_drive.controller.*soft-speed"):
        p.set("top_drive.controller", "fuzzy")
    with pytest.raises(ValueError, match=r"top_drive.inertia.*-3"):
        p.set("top_drive.inertia", "-3 kg*m^2")
    assert "z-torque" in p.to_toml()
