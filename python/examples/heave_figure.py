#!/usr/bin/python3
"""The paper's heave comparison (Fig. 6, docs/validation.md) from Python with matplotlib: the
smooth full car released from z = 100 mm, nonlinear against its linearised twin, pitch alpha
(deg) above and the front-left wheel x1 (mm) below. It also prints the largest differences
between the two runs, which `jounce compare --model full-car --ic z=100mm --t-end 5` prints.

    /usr/bin/python3 python/examples/heave_figure.py [heave.png]
"""
import sys

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import jounce  # noqa: E402


def main(out="heave.png"):
    car = jounce.Model.preset("full-car")
    runs = {"nonlinear": jounce.simulate(car, ic={"z": "100mm"}, t_end=5),
            "linearised": jounce.simulate(car.linearized(), ic={"z": "100mm"}, t_end=5)}
    nl, li = runs["nonlinear"], runs["linearised"]
    grid_nl, grid_li = nl.kind == jounce.GRID, li.kind == jounce.GRID
    for name in ("z", "alpha", "x1"):
        d = np.abs(nl[name][grid_nl] - li[name][grid_li])
        k = int(np.argmax(d))
        unit, scale = ("deg", 180 / np.pi) if name == "alpha" else ("mm", 1e3)
        print(f"{name}: largest difference {d[k] * scale:.3g} {unit} at t = "
              f"{nl.t[grid_nl][k]:.3g} s")
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    for ax, name, unit, scale in ((axes[0], "alpha", "deg", 180 / np.pi),
                                  (axes[1], "x1", "mm", 1e3)):
        ax.plot(nl.t, nl[name] * scale, "-", color="tab:blue", label="nonlinear")
        ax.plot(li.t, li[name] * scale, "--", color="tab:red", label="linearised")
        ax.set_ylabel(f"{name} ({unit})")
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[1].set_xlabel("t (s)")
    axes[0].set_title("full car, heave start z = 100 mm (paper Fig. 6)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
