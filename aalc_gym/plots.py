"""Figures of the passive model, after the paper's Figs. 3-5, 8-13 (PNG, matplotlib Agg backend).

Each function draws one figure of the calibrated passive craft (:func:`aalc_gym.presets.passive_model`) and
writes it to ``path``. Frequencies in rad/s, times in s; accelerations in g.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .constants import GRAVITY_M_S2
from .frequency_response import frequency_response, impulse_response
from .presets import passive_model, sea_state
from .responses import in_encounter_frequency, spectral_grid
from .waves import wave_frequency

SPEED_KN = 40.0
"""Speed of the paper's figures (Fn = 1.33), knots."""

_OMEGA = np.linspace(0.0, 8.0, 1601)  # rad/s


def _subplots(nrows: int, ncols: int, figsize, **kwargs):
    """A figure on the Agg canvas (no pyplot state) and its axes."""
    fig = Figure(figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path


def _amplitude_phase(axes, x, responses: dict[str, np.ndarray], ylabel: str):
    for label, r in responses.items():
        axes[0].plot(x, np.abs(r), label=label)
        axes[1].plot(x, np.degrees(np.unwrap(np.angle(r))), label=label)
    axes[0].set_ylabel(ylabel)
    axes[1].set_ylabel("phase (deg)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend()


def h33(path: Path) -> Path:
    """Paper Fig. 3: H33(omega) / H33(0), amplitude and phase, 40 kn, design condition."""
    h = frequency_response(passive_model(SPEED_KN).equations, _OMEGA)
    fig, axes = _subplots(2, 1, (7, 6), sharex=True)
    _amplitude_phase(axes, _OMEGA, {"H33 / H33(0)": h[:, 0, 0] / h[0, 0, 0], "H55 / H55(0)": h[:, 1, 1] / h[0, 1, 1]},
                     "normalised amplitude (-)")
    axes[0].set_title(f"Paper Fig. 3: normalised heave force response H33 (and H55), {SPEED_KN:g} kn (Fn 1.33)",
                      fontsize=10)
    axes[1].set_xlabel("frequency omega (rad/s)")
    return _save(fig, path)


def impulse_responses(path: Path) -> Path:
    """Paper Figs. 4-5: heave per unit heave impulse and pitch per unit pitch impulse, each divided by the
    zero-frequency limit of its H (1/s), 40 kn."""
    eq = passive_model(SPEED_KN).equations
    t, h = impulse_response(eq)
    h0 = frequency_response(eq, 0.0).real  # the inverse stiffness matrix
    keep = (t >= -1.0) & (t <= 10.0)
    fig, axes = _subplots(2, 1, (7, 6), sharex=True)
    for ax, i, fig_no, name in ((axes[0], 0, 4, "heave h33(t) / H33(0)"), (axes[1], 1, 5, "pitch h55(t) / H55(0)")):
        ax.plot(t[keep], h[keep, i, i] / h0[i, i])
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(f"{name} (1/s)")
        ax.set_title(f"Paper Fig. {fig_no}: normalised {name.split()[0]} impulse response, {SPEED_KN:g} kn")
        ax.grid(alpha=0.3)
    axes[1].set_xlabel("time t (s)")
    return _save(fig, path)


def wave_frfs(path: Path) -> Path:
    """Paper Figs. 8-9: heave and bow motion per unit wave amplitude vs encounter frequency, 40 kn."""
    model = passive_model(SPEED_KN)
    omega_e = np.linspace(0.05, 8.0, 1600)
    frf = model.wave_frf(wave_frequency(omega_e, model.speed_m_s))
    fig, axes = _subplots(2, 2, (11, 6), sharex=True)
    _amplitude_phase(axes[:, 0], omega_e, {"heave h (down) / eta0 (up)": frf.heave}, "amplitude (m/m)")
    _amplitude_phase(axes[:, 1], omega_e, {"bow motion h_B (down) / eta0 (up)": frf.bow_motion}, "amplitude (m/m)")
    axes[0, 0].set_title(f"Paper Fig. 8: heave in head waves, {SPEED_KN:g} kn")
    axes[0, 1].set_title(f"Paper Fig. 9: bow motion in head waves, {SPEED_KN:g} kn")
    for ax in axes[1]:
        ax.set_xlabel("encounter frequency omega_e (rad/s)")
    return _save(fig, path)


def spectra(path: Path, sea_state_number: int = 2) -> Path:
    """Paper Figs. 11-13: wave, pitch and bow-acceleration spectra vs encounter frequency, 40 kn, sea
    state 2 (preset Hs and Tp), with their significant values."""
    model = passive_model(SPEED_KN)
    sea = sea_state(sea_state_number)
    sig = model.significant_values(sea)
    s = in_encounter_frequency(model.response_spectra(sea, spectral_grid(sea)), model.speed_m_s)
    we = s["omega_e_rad_s"]
    panels = (
        (11, "wave elevation", s["wave"], "S_eta (m^2 s)", f"Hs = {sig['wave_m']:.2f} m"),
        (12, "pitch angle", s["pitch"] * np.degrees(1.0) ** 2, "S_theta (deg^2 s)",
         f"significant pitch = {sig['pitch_deg']:.2f} deg"),
        (13, "bow acceleration", s["bow_accel"] / GRAVITY_M_S2**2, "S_aB (g^2 s)",
         f"significant bow acceleration = {sig['bow_accel_g']:.2f} g"),
    )
    fig, axes = _subplots(3, 1, (7, 9), sharex=True)
    for ax, (fig_no, name, density, ylabel, note) in zip(axes, panels, strict=True):
        ax.plot(we, density)
        ax.set_ylabel(ylabel)
        ax.set_title(f"Paper Fig. {fig_no}: {name} spectrum, {SPEED_KN:g} kn, sea state {sea_state_number} "
                     f"(Hs {sea.hs_m:g} m, Tp {sea.tp_s:g} s)", fontsize=10)
        ax.text(0.97, 0.9, note, transform=ax.transAxes, ha="right", va="top")
        ax.grid(alpha=0.3)
    axes[-1].set_xlim(0.0, 10.0)
    axes[-1].set_xlabel("encounter frequency omega_e (rad/s)")
    return _save(fig, path)


def magnification(path: Path) -> Path:
    """Paper Fig. 10 (for comparison): resonant magnification vs speed, 25-50 kn: peaks of |H33|/|H33(0)| and
    |H55|/|H55(0)| (force responses) and of the wave FRFs heave per amplitude and pitch per slope."""
    speeds = np.linspace(25.0, 50.0, 11)
    omega_e = np.linspace(1.5, 6.0, 901)  # the resonance band, away from the long-wave limit
    peaks = []
    for v in speeds:
        model = passive_model(v)
        h = np.abs(frequency_response(model.equations, _OMEGA))
        frf = model.wave_frf(wave_frequency(omega_e, model.speed_m_s))
        peaks.append([(h[:, 0, 0] / h[0, 0, 0]).max(), (h[:, 1, 1] / h[0, 1, 1]).max(),
                      np.abs(frf.heave).max(), np.abs(frf.pitch_per_slope).max()])
    rows = np.array(peaks)
    fig, ax = _subplots(1, 1, (7, 4.5))
    labels = ("force response |H33|/|H33(0)|", "force response |H55|/|H55(0)|",
              "heave in waves |h/eta0| (omega_e 1.5-6 rad/s)", "pitch per slope in waves (omega_e 1.5-6 rad/s)")
    for col, (label, style) in enumerate(zip(labels, ("-", "-", "--", "--"), strict=True)):
        ax.plot(speeds, rows[:, col], style, marker="o", label=label)
    ax.set_xlabel("craft speed (kn)")
    ax.set_ylabel("peak magnification (-)")
    ax.set_title("Paper Fig. 10 (compare): magnification at resonance vs speed")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


FIGURES = {
    "fig03_h33.png": h33,
    "fig04_05_impulse_responses.png": impulse_responses,
    "fig08_09_wave_frfs.png": wave_frfs,
    "fig10_magnification.png": magnification,
    "fig11_13_spectra.png": spectra,
}
"""File name -> drawing function, for :func:`write_all`."""


def write_all(out_dir: Path) -> list[Path]:
    """Draw every figure of :data:`FIGURES` into ``out_dir``; returns the paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [draw(out_dir / name) for name, draw in FIGURES.items()]
