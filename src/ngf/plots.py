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


def drag_curve(path: Path, curves, paper_plateau: float, insets: dict, mu_s: float, title: str = ""):
    """Paper Fig. 2: ``F/(P_a D)`` against ``V sqrt(rho_s/P_a)`` (log x), the paper's plateau
    dashed; insets: the region ``mu > mu_s`` (black) around the intruder at the given speeds."""
    fig = plt.figure(figsize=(6.4, 4.4))
    ax = fig.add_axes([0.12, 0.12, 0.84, 0.8])
    for label, v, f in curves:
        order = np.argsort(v)
        ax.plot(np.asarray(v)[order], np.asarray(f)[order], "o-", ms=4, label=label)
    ax.axhline(paper_plateau, ls="--", color="k", lw=1, label=f"paper: $F_c/P_aD$ = {paper_plateau}")
    ax.set_xscale("log")
    ax.set_xlabel(r"$V\sqrt{\rho_s/P_a}$")
    ax.set_ylabel(r"$F/(P_a D)$")
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    for k, (speed, data) in enumerate(sorted(insets.items())):
        inset = fig.add_axes([0.17 + 0.21 * k, 0.36, 0.19, 0.27])  # above the flat low-speed part
        x, y, mu = data["x_over_d"], data["y_over_d"], data["stress_ratio"]
        n = int(round(np.sqrt(len(x))))
        M = np.asarray(mu).reshape(n, n)
        inset.contourf(np.asarray(x).reshape(n, n), np.asarray(y).reshape(n, n), np.where(np.isnan(M), 0, M > mu_s),
                       levels=[-0.5, 0.5, 1.5], colors=["0.85", "k"])
        inset.add_patch(plt.Circle((0, 0), 1.0, color="w"))
        inset.set_aspect("equal")
        inset.set_xticks([])
        inset.set_yticks([])
        inset.set_title(f"V = {speed:g}", fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    fig.savefig(path, dpi=130)
    plt.close(fig)


CREEP_SPEED_LABEL = r"$|V_c|\sqrt{\rho_s/P_a}$ (against the wall)"


def _finish(fig, path: Path, *axes) -> None:
    """Legend and grid on ``axes``, then write the figure and free it."""
    for ax in axes:
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def creep_against_wall_speed(path: Path, curves, slope, paper_slope: float):
    """Paper Fig. 3: ``|V_c|`` against ``Omega R_i`` (log-log) with the fitted and the paper's
    rate-independent lines ``|V_c| = slope Omega R_i``."""
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    for label, w, v in curves:
        ax.loglog(w, np.abs(v), "o", label=label)
    w_all = np.concatenate([np.asarray(c[1]) for c in curves])
    line = np.array([w_all.min(), w_all.max()])
    if slope is not None:
        ax.loglog(line, slope * line, "-", lw=1, label=f"ngf: $V_c = {slope:.3g}\\,\\Omega R_i$")
    ax.loglog(line, paper_slope * line, "--", color="k", lw=1, label=f"paper: $V_c = {paper_slope:g}\\,\\Omega R_i$")
    ax.set_xlabel(r"$\Omega R_i\sqrt{\rho_s/P_a}$")
    ax.set_ylabel(CREEP_SPEED_LABEL)
    _finish(fig, path, ax)


def creep_against_force(path: Path, curves, ratio: bool, drag=None):
    """Paper Fig. 4: ``|V_c|`` (log) against ``F/F_c`` (or ``F/(P_a D)``); ``drag`` an
    optional ``(force, speed)`` drag curve overlaid dashed."""
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    _creep_force_axes(ax, curves, ratio, drag)
    _finish(fig, path, ax)


def creep_panels(path: Path, panels):
    """Paper Fig. S3: a panel per geometry, ``(title, curves, drag)`` each, of ``|V_c|``
    against ``F/F_c`` (a curve per wall speed) with that geometry's drag curve; one log axis."""
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8), sharey=True, squeeze=False)
    for ax, (title, curves, drag) in zip(axes[0], panels):
        _creep_force_axes(ax, curves, True, drag)
        ax.set_title(title, fontsize=9)
    for ax in axes[0][1:]:
        ax.set_ylabel("")
    _finish(fig, path, *axes[0])


def _creep_force_axes(ax, curves, ratio: bool, drag) -> None:
    for label, f, v in curves:
        ax.semilogy(f, np.abs(v), "o-", ms=4, label=label)
    if drag is not None:
        order = np.argsort(drag[0])
        ax.semilogy(np.asarray(drag[0])[order], np.abs(np.asarray(drag[1]))[order], "--", color="k", lw=1,
                    label="drag curve, wall at rest")
        ax.set_xlim(min(np.min(c[1]) for c in curves) - 0.05, max(np.max(c[1]) for c in curves) + 0.1)
    ax.set_xlabel(r"$F/F_c$" if ratio else r"$F/(P_a D)$")
    ax.set_ylabel(CREEP_SPEED_LABEL)


def _yield_map(ax, data, mu_s: float, title: str) -> None:
    """``mu`` contours around the intruder with the region ``mu > mu_s`` in black."""
    x, y, mu = (np.asarray(data[k]) for k in ("x_over_d", "y_over_d", "stress_ratio"))
    n = int(round(np.sqrt(len(x))))
    X, Y, M = x.reshape(n, n), y.reshape(n, n), mu.reshape(n, n)
    cs = ax.contourf(X, Y, M, levels=20, cmap="viridis")
    ax.contourf(X, Y, np.where(np.isnan(M), 0, M > mu_s), levels=[0.5, 1.5], colors=["k"])
    ax.add_patch(plt.Circle((0, 0), 1.0, color="w"))
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=8)
    ax.set_xlabel(r"$(x - x_c)/d$")
    plt.colorbar(cs, ax=ax, shrink=0.8, label=r"$\mu$")


def creep_fields(path: Path, cases, mu_s: float, centre_radius: float, inner_radius: float):
    """Paper Fig. 5: (a) ``mu`` near the intruder for each case (``mu > mu_s`` black);
    (b) the fluidity on the radial path from the inner wall to the intruder.

    ``cases``: ``(label, near_field, radial_profile)`` with the tables of the Results.
    """
    fig, axes = plt.subplots(1, len(cases) + 1, figsize=(4.2 * (len(cases) + 1), 3.8))
    for ax, (label, near, _) in zip(axes, cases):
        _yield_map(ax, near, mu_s, label)
    ax = axes[-1]
    for label, _, prof in cases:
        r, g = np.asarray(prof["r_over_d"]), np.asarray(prof["fluidity"], dtype=float)
        path_to = r <= centre_radius
        ax.semilogy(r[path_to] - inner_radius, g[path_to], label=label)
    ax.set_xlabel(r"$(r - R_i)/d$")
    ax.set_ylabel(r"$g\,d\sqrt{\rho_s/P_a}$")
    _finish(fig, path, ax)


def intruder_fields(path: Path, near: dict, profile: dict, mu_s: float, inner_radius: float, title: str = ""):
    """One intruder run: ``mu`` around the intruder (``mu > mu_s`` black) and the fluidity
    and ``mu`` on the radial line through its centre."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(9.0, 3.8))
    _yield_map(a, near, mu_s, title)
    r = np.asarray(profile["r_over_d"]) - inner_radius
    b.semilogy(r, np.abs(np.asarray(profile["fluidity"], dtype=float)), label="fluidity")
    b.set_xlabel(r"$(r - R_i)/d$")
    b.set_ylabel(r"$g\,d\sqrt{\rho_s/P_a}$")
    c = b.twinx()
    c.plot(r, np.asarray(profile["stress_ratio"], dtype=float), color="C1", lw=1, label=r"$\mu$")
    c.axhline(mu_s, color="C1", ls=":", lw=1)
    c.set_ylabel(r"$\mu$ (dotted: $\mu_s$)")
    _finish(fig, path, b)


def history(path: Path, time, series) -> None:
    """A time-stepped run: each ``(label, values)`` of ``series`` against time (log axes)."""
    fig, axes = plt.subplots(len(series), 1, figsize=(6, 2.2 * len(series)), sharex=True)
    for ax, (label, values) in zip(np.atleast_1d(axes), series):
        values = np.asarray(values, dtype=float)
        ax.plot(time, values, ".-", ms=3, label=label)
        ax.set_xscale("log")
        if np.all(values > 0):
            ax.set_yscale("log")
        ax.set_ylabel(label)
    np.atleast_1d(axes)[-1].set_xlabel("t sqrt(P_a/rho_s)/d")
    _finish(fig, path, *np.atleast_1d(axes))


def shear_zone_profiles(path: Path, curves, fits, split_radius: float):
    """The split-bottom cell's surface profiles ``omega/Omega`` against ``r/d`` (``curves``:
    ``(label, r, omega)``), each with its fitted error function dashed (``fits``:
    ``(r, erf profile)`` in the same order); the split ``R_s`` dotted."""
    fig, ax = plt.subplots(figsize=(5.6, 4.0))
    for (label, r, w), (rf, wf) in zip(curves, fits):
        line, = ax.plot(r, w, label=label)
        ax.plot(rf, wf, "--", color=line.get_color(), lw=1)
    ax.axvline(split_radius, ls=":", color="k", lw=1, label=f"$R_s$ = {split_radius:g} d")
    ax.plot([], [], "--", color="0.4", lw=1, label="erf fit")
    ax.set_xlabel(r"$r/d$")
    ax.set_ylabel(r"$\omega/\Omega$ at the surface")
    ax.set_ylim(-0.02, 1.02)
    _finish(fig, path, ax)


def shear_zone_laws(path: Path, H_over_Rs, shift, law_shift, H, W, exponent: float | None):
    """Left: ``(R_s - R_c)/R_s`` against ``H/R_s`` (log-log) with the experiments'
    ``(H/R_s)^(5/2)``; right: ``W/d`` against ``H/d`` with the fitted power and a line of
    slope 2/3 through the middle point."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.8))
    a.loglog(H_over_Rs, shift, "o", label="ngf (erf fit)")
    a.loglog(H_over_Rs, law_shift, "--", color="k", lw=1, label=r"experiments: $(H/R_s)^{5/2}$")
    a.set_xlabel(r"$H/R_s$")
    a.set_ylabel(r"$(R_s - R_c)/R_s$")
    H, W = np.asarray(H, float), np.asarray(W, float)
    b.loglog(H, W, "o", label="ngf" + (f": $W \\sim H^{{{exponent:.2f}}}$" if exponent is not None else ""))
    mid = len(H) // 2
    b.loglog(H, W[mid] * (H / H[mid]) ** (2 / 3), "--", color="k", lw=1, label=r"experiments: $W \sim H^{2/3}$")
    b.set_xlabel(r"$H/d$")
    b.set_ylabel(r"$W/d$")
    _finish(fig, path, a, b)


def shear_zone_bulk(path: Path, grid: dict, depth: dict, split_radius: float, title: str = ""):
    """The shear zone in the bulk, as Fenistein & van Hecke draw it: contours of
    ``omega/Omega`` (0.1 ... 0.9) in the meridian plane ``(r, z)`` and the fitted centre
    ``R_c(z)`` with ``R_c -+ W`` at each height (``depth``: ``z``, ``centre``, ``width``)."""
    r, z, w = (np.asarray(grid[k], float) for k in ("r_over_d", "z_over_d", "v_over_wall_speed"))
    n_z = int(np.sum(r == r[0]))  # the grid is flattened with z varying fastest
    shape = (len(r) // n_z, n_z)
    fig, ax = plt.subplots(figsize=(7.2, 3.6))
    cs = ax.contour(r.reshape(shape), z.reshape(shape), w.reshape(shape), levels=np.linspace(0.1, 0.9, 9),
                    cmap="viridis", linewidths=1)
    ax.clabel(cs, fmt="%.1f", fontsize=6)
    zc, c, wd = (np.asarray(depth[k], float) for k in ("z", "centre", "width"))
    ax.plot(c, zc, "o-", color="C3", ms=3, label=r"centre $R_c(z)$ (erf fit)")
    ax.fill_betweenx(zc, c - wd, c + wd, color="C3", alpha=0.15, label=r"$R_c \pm W$")
    ax.axvline(split_radius, ls=":", color="k", lw=1, label=f"$R_s$ = {split_radius:g} d")
    ax.set_xlim(max(0.0, float(np.min(c - 3 * wd))), float(r.max()))  # the zone and the wall, not the resting core
    ax.set_xlabel(r"$r/d$")
    ax.set_ylabel(r"$z/d$")
    ax.set_aspect("equal")
    if title:
        ax.set_title(title, fontsize=9)
    _finish(fig, path, ax)


def stopping_height(path: Path, theta, H_stop, theta_line, closed_form_line, yield_angle: float):
    """``H_stop/d`` against the incline angle: the flowing branch's end (points) and the
    closed form ``pi A/(2 sqrt(tan theta - mu_s))`` (line); the yield angle dotted."""
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    ax.plot(theta_line, closed_form_line, "-", color="k", lw=1, label=r"closed form $\pi A/(2\sqrt{\tan\theta-\mu_s})$")
    ax.plot(theta, H_stop, "o", label="ngf: end of the flowing branch")
    ax.axvline(yield_angle, ls=":", color="k", lw=1, label=rf"$\theta_s$ = {yield_angle:.2f}$^\circ$")
    ax.set_xlabel(r"$\theta$ [deg]")
    ax.set_ylabel(r"$H_{stop}/d$")
    ax.set_yscale("log")
    _finish(fig, path, ax)
