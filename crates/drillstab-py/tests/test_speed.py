"""A sweep from Python is at least as fast per point as the CLI's.

The same work on both sides: build the model, W0_max at 16 speeds (in parallel on the
library's threads) and the threshold speed, which `drillstab wob-limit` computes with its
curve. The CLI's time includes its process start and JSON printing (milliseconds); the
best of five interleaved runs of each is compared, with 10 % allowed for timing noise on
a shared machine.
"""

import time

import drillstab
from conftest import run_cli

SPEEDS = "60 rpm..240 rpm"
POINTS = 16


def best_of(runs, f):
    best = float("inf")
    for _ in range(runs):
        start = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - start)
    return best


def test_sweep_at_least_as_fast_per_point_as_the_cli(cli):
    def python():
        model = drillstab.Model(drillstab.Params.default())
        curve = model.wob_limit(SPEEDS, points=POINTS)
        model.threshold()
        assert len(curve) == POINTS

    def command():
        run_cli(cli, "wob-limit", "--speed", SPEEDS, "--points", str(POINTS), "--json")

    py_best, cli_best = float("inf"), float("inf")
    for _ in range(5):
        py_best = min(py_best, best_of(1, python))
        cli_best = min(cli_best, best_of(1, command))
    print(f"\nW0_max sweep of {POINTS} speeds + threshold: Python {py_best / POINTS * 1e3:.1f} ms "
          f"per speed, CLI {cli_best / POINTS * 1e3:.1f} ms per speed")
    assert py_best <= 1.10 * cli_best, (py_best, cli_best)
