"""Figures of the training run and of the comparison (matplotlib, Agg backend, PNG files)."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def learning_curve_plot(rows, path: Path, algorithm: str = "PPO") -> None:
    """Mean cost per step (passive ~ 1) on held-out episodes against training steps of ``algorithm``."""
    steps = [r[0] for r in rows]
    mean = [r[1] for r in rows]
    std = [r[2] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.errorbar(steps, mean, yerr=std, marker="o", capsize=3)
    ax.axhline(1.0, color="grey", ls="--", label="passive (about 1)")
    ax.set(xlabel="training steps", ylabel="cost per step", title=f"{algorithm} on held-out episodes")
    ax.set_ylim(bottom=0)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _focus(comp) -> int:
    """Index of the condition the single-condition figures show: 40 kn sea state 2 (design) if compared,
    else the first."""
    for i, c in enumerate(comp.conditions):
        if c.speed_kn == 40 and c.sea_state == 2 and c.condition == "design":
            return i
    return 0


def spectra_plot(comp, path: Path) -> None:
    """Bow-acceleration spectra (Welch, per episode, averaged) of every controller, one panel per condition."""
    from scipy.signal import welch

    n = len(comp.conditions)
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n, 3.4), squeeze=False)
    for ax, cond, recs in zip(axes[0], comp.conditions, comp.records, strict=True):
        peak = 0.0
        for j, (name, rec) in enumerate(recs.items()):
            episodes = rec.bow_accel_g.reshape(-1, rec.episode_steps)
            nper = min(256, rec.episode_steps)
            freq, psd = welch(episodes, fs=1 / comp.dt_s, nperseg=nper, axis=-1)
            density = psd.mean(axis=0) / (2 * np.pi)  # per rad/s
            peak = max(peak, density.max())
            ax.semilogy(2 * np.pi * freq, density, label=name, color=f"C{j}")
        ax.set(title=f"row {cond.row}: {cond.speed_kn:g} kn, Hs {cond.hs_m:g} m", xlabel="omega_e (rad/s)",
               xlim=(0, 20), ylim=(peak * 1e-4, peak * 2))
    axes[0][0].set_ylabel("bow accel. spectrum (g^2 s/rad)")
    axes[0][-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def clearance_plot(comp, path: Path, seconds: float = 30.0) -> None:
    """Bow clearance (clearance minus relative bow motion, m; contact below zero) over the first episode, at
    the focus condition and at the one where the passive craft touches the water most."""
    contact = [recs["passive"].contact.mean() for recs in comp.records]
    shown = sorted({_focus(comp), int(np.argmax(contact))})
    fig, axes = plt.subplots(len(shown), 1, figsize=(10, 3.2 * len(shown)), squeeze=False)
    for ax, i in zip(axes[:, 0], shown, strict=True):
        cond, recs = comp.conditions[i], comp.records[i]
        for j, (name, rec) in enumerate(recs.items()):
            steps = min(rec.episode_steps, int(round(seconds / comp.dt_s)))
            t = comp.dt_s * np.arange(1, steps + 1)
            ax.plot(t, rec.clearance_m - rec.rel_bow_motion_m[:steps], label=name, lw=1, color=f"C{j}")
        ax.axhline(0, color="k", lw=0.8)
        ax.set(xlabel="time (s)", ylabel="bow clearance (m)", title=f"Bow clearance, row {cond.row}: {cond.label}")
    axes[0][0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # one legend, beside the panels
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def reduction_plot(comp, path: Path) -> None:
    """% change vs passive of significant bow acceleration and relative bow motion, per condition."""
    controllers = comp.controllers[1:]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    x = np.arange(len(comp.conditions))
    width = 0.8 / max(len(controllers), 1)
    for ax, key, title in zip(axes, ("bow_accel_g", "rel_bow_motion_m"),
                              ("significant bow acceleration", "significant relative bow motion"), strict=True):
        for j, name in enumerate(controllers):
            change = [comp.change_pct(i, name)[key] for i in range(len(comp.conditions))]
            ax.bar(x + (j - (len(controllers) - 1) / 2) * width, change, width, label=name, color=f"C{j + 1}")
        ax.set_xticks(x, [f"row {c.row}\n{c.speed_kn:g} kn Hs {c.hs_m:g}" for c in comp.conditions], fontsize=8)
        ax.axhline(0, color="k", lw=0.8)
        ax.set(title=f"Change in {title}")
    axes[0].set_ylabel("% vs passive")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
