"""W0_max(Ω) and a simulation from Python, plotted with matplotlib.

    pip install ./crates/drillstab-py matplotlib
    python examples/python/wob_limit_and_simulation.py [--out DIR] [--params FILE]
        [--speed "150 rpm"] [--wob "100 kN" --wob "250 kN"]

Writes DIR/wob_limit.png (the maximum allowable WOB against rotary speed, with the
threshold speed and the operating points simulated) and DIR/simulation.png (bit speed and
WOB at the bit over time at those points; on the default set 100 kN at 150 rpm lies in
the stable region and 250 kN above W0_max, where stick-slip grows).
matplotlib is needed only here, not by the package or its tests.
"""

import argparse
from pathlib import Path

import numpy as np

import drillstab

RPM = 60 / (2 * np.pi)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("."), help="output directory")
    parser.add_argument("--params", type=Path, help="parameter file (.toml/.json)")
    parser.add_argument("--duration", default="30 s", help='simulated time, e.g. "30 s"')
    parser.add_argument("--speed", default="150 rpm", help="rotary speed of the simulations")
    parser.add_argument("--wob", action="append", help="WOB of a simulation (repeatable)")
    args = parser.parse_args()
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise SystemExit("this example plots with matplotlib: pip install matplotlib")

    params = drillstab.Params.from_file(args.params) if args.params else drillstab.Params.default()
    model = drillstab.Model(params)
    print(model)

    # W0_max at 40 speeds (in parallel on the library's threads) and the threshold speed
    curve = model.wob_limit("40 rpm..300 rpm", points=40)
    threshold = model.threshold()
    limited = ~np.isnan(curve.wob_max_N)
    k = int(np.nanargmax(curve.wob_max_N))
    peak_speed, peak_wob = curve.speed_rad_s[k], curve.wob_max_N[k]
    print(f"largest W0_max {peak_wob / 1e3:.1f} kN at {peak_speed * RPM:.0f} rpm")
    if threshold is not None:
        print(f"threshold speed {threshold.speed_rad_s * RPM:.1f} rpm ({threshold.mechanism})")

    runs = []
    for wob_text in args.wob or ["100 kN", "250 kN"]:
        verdict = model.point(args.speed, wob_text)
        speed, wob = verdict.steady.speed_rad_s, verdict.steady.wob_N
        run = model.simulate(speed, wob, args.duration, perturb="1 rad/s", rows=4000)
        print(
            f"{speed * RPM:.0f} rpm, {wob / 1e3:.1f} kN: linear verdict "
            f"{'stable' if verdict.stable else 'unstable (' + str(verdict.mechanism) + ')'}, "
            f"simulated {run['summary']['regime']}, "
            f"stick-slip severity {run['summary']['stick_slip_severity']:.3f}"
        )
        runs.append((speed, wob, run))

    args.out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(curve.speed_rad_s[limited] * RPM, curve.wob_max_N[limited] / 1e3, "o-", label="W0_max")
    ax.axhline(model.wearflat_force_N / 1e3, color="grey", ls=":", label="wearflat load W_f")
    if threshold is not None:
        ax.axvline(threshold.speed_rad_s * RPM, color="C3", ls="--",
                   label=f"threshold speed ({threshold.mechanism})")
    for speed, wob, run in runs:
        ax.plot(speed * RPM, wob / 1e3, "kx", ms=9)
        ax.annotate(run["summary"]["regime"], (speed * RPM, wob / 1e3),
                    textcoords="offset points", xytext=(6, 4))
    ax.set_xlabel("rotary speed [rpm]")
    ax.set_ylabel("WOB [kN]")
    ax.set_title("Maximum allowable WOB (stable below the curve)")
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(args.out / "wob_limit.png", dpi=120)

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for n, (speed, wob, run) in enumerate(runs):
        label = f"W0 = {wob / 1e3:.0f} kN ({run['summary']['regime']})"
        # the first run on top: a steady run stays visible in front of an oscillating one
        style = dict(lw=0.8, label=label, zorder=len(runs) - n)
        axes[0].plot(run["t_s"], run["bit_speed_rad_s"] * RPM, **style)
        axes[1].plot(run["t_s"], run["wob_bit_N"] / 1e3, **style)
    axes[0].axhline(runs[0][0] * RPM, color="grey", ls=":")
    axes[0].set_ylabel("bit speed [rpm]")
    axes[1].set_ylabel("WOB at the bit [kN]")
    axes[1].set_xlabel("time [s]")
    axes[0].legend(loc="upper right", fontsize="small")
    axes[0].set_title(f"Simulation at {runs[0][0] * RPM:.0f} rpm")
    fig.tight_layout()
    fig.savefig(args.out / "simulation.png", dpi=120)
    print(f"wrote {args.out / 'wob_limit.png'} and {args.out / 'simulation.png'}")


if __name__ == "__main__":
    main()
