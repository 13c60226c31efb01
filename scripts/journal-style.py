#!/usr/bin/env python3
"""The impact and regime-map figures redrawn by matplotlib to a journal's style sheet, from
the CSVs `gearscope figure` writes beside its images: a second opinion to hold gearscope's own
figures against, at the printed size.

    python3 -m venv .venv && .venv/bin/pip install matplotlib numpy
    gearscope figure all --size one-column --format pdf --out figs --force
    .venv/bin/python scripts/journal-style.py figs            # writes figs/matplotlib/*.pdf

The style: 85 mm (one column) or 170 mm (two columns) wide, 7 pt DejaVu Sans, 0.5 pt axes,
ticks inside, the Okabe–Ito palette, markers with shapes as well as colours.
"""
import csv
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MM = 1 / 25.4
OKABE_ITO = ["#0072B2", "#E69F00", "#D55E00", "#009E73", "#CC79A7", "#56B4E9", "#F0E442"]
STYLE = {
    "font.family": "DejaVu Sans",
    "font.size": 7,
    "axes.linewidth": 0.5,
    "axes.titlesize": 7,
    "axes.labelsize": 7,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.major.width": 0.5,
    "ytick.major.width": 0.5,
    "lines.linewidth": 0.75,
    "legend.fontsize": 6,
    "legend.frameon": False,
    "axes.prop_cycle": matplotlib.cycler(color=OKABE_ITO),
    "savefig.dpi": 600,
}


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def impact(dir_: Path, name: str, width_mm: float):
    """The four δ(t) panels of an impact figure with its located events."""
    path = dir_ / f"{name}.csv"
    if not path.exists():
        return None
    data = rows(path)
    axis = list(data[0].keys())[0]
    panels = defaultdict(lambda: {"trace": [], "separation": [], "back-flank-hit": []})
    for r in data:
        panels[r[axis]][r["event"]].append((float(r["t_s"]), float(r["delta_m"]), float(r["b"])))
    fig, axes = plt.subplots(2, 2, figsize=(width_mm * MM, 0.62 * width_mm * MM),
                             constrained_layout=True)
    for ax, (value, p) in zip(axes.flat, panels.items()):
        trace = p["trace"]
        if not trace:
            continue
        b = trace[0][2]
        t0 = trace[0][0]
        ax.axhspan(-b * 1e6, b * 1e6, color="0.92", lw=0)
        ax.plot([(t - t0) * 1e3 for t, _, _ in trace], [d * 1e6 for _, d, _ in trace],
                color=OKABE_ITO[0])
        for kind, marker, colour in [("separation", "o", OKABE_ITO[1]),
                                     ("back-flank-hit", "v", OKABE_ITO[2])]:
            ev = p[kind]
            ax.plot([(t - t0) * 1e3 for t, _, _ in ev], [d * 1e6 for _, d, _ in ev],
                    ls="none", marker=marker, ms=3, color=colour, label=kind)
        ax.set_title(f"{axis} = {value}")
        ax.set_xlabel("t − t₀ [ms]")
        ax.set_ylabel("δ [µm]")
    axes.flat[0].legend(loc="upper right")
    return fig


def regime_map(dir_: Path, name: str, width_mm: float):
    """The impact class of every map cell."""
    path = dir_ / f"{name}.csv"
    if not path.exists():
        return None
    data = rows(path)
    y_key = list(data[0].keys())[4]
    classes = {"none": 0, "single": 1, "double": 2}
    nx = max(int(r["ix"]) for r in data) + 1
    ny = max(int(r["iy"]) for r in data) + 1
    grid = [[float("nan")] * nx for _ in range(ny)]
    for r in data:
        grid[int(r["iy"])][int(r["ix"])] = classes.get(r["impact"], float("nan"))
    xs = sorted({float(r["omega"]) for r in data})
    ys = sorted({float(r[y_key]) for r in data})
    fig, ax = plt.subplots(figsize=(width_mm * MM, 0.7 * width_mm * MM), constrained_layout=True)
    cmap = matplotlib.colors.ListedColormap(OKABE_ITO[:3])
    im = ax.pcolormesh(xs, [y * 1e6 for y in ys], grid, cmap=cmap, vmin=-0.5, vmax=2.5,
                       shading="nearest")
    bar = fig.colorbar(im, ax=ax, ticks=[0, 1, 2])
    bar.ax.set_yticklabels(["none", "single", "double"])
    ax.set_xlabel("ω [rad/s]")
    ax.set_ylabel(f"{y_key} [µm]")
    return fig


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    dir_ = Path(sys.argv[1])
    out = dir_ / "matplotlib"
    out.mkdir(exist_ok=True)
    plt.rcParams.update(STYLE)
    for width, tag in [(85.0, "one-column"), (170.0, "two-column")]:
        for name in ["impact-omega", "impact-b", "impact-er"]:
            fig = impact(dir_, name, width)
            if fig:
                fig.savefig(out / f"{name}-{tag}.pdf")
                fig.savefig(out / f"{name}-{tag}.png")
                plt.close(fig)
        for name in ["map-omega-b", "map-omega-er"]:
            fig = regime_map(dir_, name, width)
            if fig:
                fig.savefig(out / f"{name}-{tag}.pdf")
                fig.savefig(out / f"{name}-{tag}.png")
                plt.close(fig)
    print(f"matplotlib figures -> {out}")


if __name__ == "__main__":
    main()
