"""The study's figure: the class-by-speed maps and the crossing rates."""

from __future__ import annotations

import numpy as np


def _map(ax, figure, levels, values, title, fmt, cmap="viridis"):
    grid = np.array([[values[(c, v)] for v in levels.speeds] for c in levels.classes])
    mesh = ax.imshow(grid, cmap=cmap, aspect="auto", origin="lower")
    ax.set_xticks(range(len(levels.speeds)), [f"{v:g}" for v in levels.speeds])
    ax.set_yticks(range(len(levels.classes)), levels.classes)
    ax.set_xlabel("speed, km/h")
    ax.set_ylabel("ISO 8608 class")
    ax.set_title(title, fontsize=9)
    top = np.nanmax(grid) if np.isfinite(grid).any() else 1.0
    for i in range(grid.shape[0]):
        for k in range(grid.shape[1]):
            ax.text(k, i, fmt(grid[i, k]), ha="center", va="center", fontsize=7,
                    color="w" if grid[i, k] < 0.6 * top else "k")
    figure.colorbar(mesh, ax=ax)


def draw_class_by_speed(figure, measured):
    """Four panels: P(lift-off on the stretch), airborne s/km, DLC (maps of class by
    speed), and the crossing rates of the linear class against Rice and the kink model."""
    levels, lifted, theory = measured["levels"], measured["lifted"], measured["theory"]
    axes = figure.subplots(2, 2)
    _map(axes[0, 0], figure, levels, {k: c.probability for k, c in lifted.items()},
         "P(a wheel leaves the road on the stretch)", lambda x: f"{x:.2f}")
    _map(axes[0, 1], figure, levels, {k: c.airborne.value for k, c in lifted.items()},
         "airborne time, s/km (both wheels)", lambda x: f"{x:.3g}")
    _map(axes[1, 0], figure, levels, {k: c.dlc.value for k, c in lifted.items()},
         "dynamic load coefficient (unilateral tyre)", lambda x: f"{x:.2f}")
    ax = axes[1, 1]
    speeds = np.array(levels.speeds)
    for index, road_class in enumerate(levels.classes):
        colour = f"C{index}"
        ax.semilogy(speeds, [theory[(road_class, v)].crossing_rate for v in levels.speeds], "-",
                    color=colour, lw=1, label=f"{road_class}: kink model")
        rates = np.array([lifted[(road_class, v)].rate.value for v in levels.speeds])
        shown = rates > 0
        ax.semilogy(speeds[shown], rates[shown], "s", color=colour, ms=4, mfc="none",
                    label=f"{road_class}: lift-offs, runs")
    cls = levels.linear_class
    ax.semilogy(speeds, [theory[(cls, v)].rice_rate for v in levels.speeds], "k--", lw=1,
                label=f"{cls}: Rice, band-limited")
    linear = [measured["linear"][v].rate for v in levels.speeds]
    values = np.array([r.value for r in linear])
    shown = values > 0
    low = np.array([max(r.low, 1e-300) for r in linear])
    high = np.array([r.high for r in linear])
    ax.errorbar(speeds[shown], values[shown],
                yerr=[(values - np.minimum(low, values))[shown], (high - values)[shown]],
                fmt="k.", ms=5, label=f"{cls}: linear runs, crossings (95 %)")
    floor = min([theory[(c, v)].crossing_rate for c, v in levels.cells] + list(values[shown]))
    ax.set_ylim(bottom=max(floor / 10.0, 1e-6))
    ax.set_xlabel("speed, km/h")
    ax.set_ylabel("per wheel, 1/s")
    ax.set_title("down-crossings of zero by the tyre force: runs, kink model, Rice",
                 fontsize=9)
    ax.legend(fontsize=6, ncol=2)
    figure.tight_layout()


__all__ = ["draw_class_by_speed"]
