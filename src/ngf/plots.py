"""Matplotlib figures (Agg backend; no screen needed). Plots read Results, never solve."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def velocity_profile(path: Path, curves: list[tuple[str, np.ndarray, np.ndarray]], points=None, title=""):
    """Paper Fig. S1: ``v/(Omega R_i)`` against ``(r - R_i)/d``, linear and log scales.

    ``curves`` is a list of ``(label, distance, velocity_ratio)``; ``points`` an optional
    ``(label, distance, velocity_ratio)`` of measured data.
    """
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, log in zip(axes, (False, True)):
        for label, x, v in curves:
            ax.plot(x, v, label=label)
        if points is not None:
            ax.plot(points[1], points[2], "o", mfc="none", label=points[0])
        ax.set_xlabel(r"$(r - R_i)/d$")
        ax.set_ylabel(r"$v/(\Omega R_i)$")
        if log:
            ax.set_yscale("log")
            ax.set_ylim(1e-6, 1.5)
            ax.set_xlim(0, 40)
        else:
            ax.set_xlim(0, 20)
            ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
