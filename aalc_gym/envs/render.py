"""Side view of the craft in its waves, as an RGB array (matplotlib, off-screen)."""

from __future__ import annotations

import numpy as np

WIDTH_PX, HEIGHT_PX, DPI = 640, 320, 80


def side_view(env) -> np.ndarray:
    """RGB image (HEIGHT_PX, WIDTH_PX, 3) of the craft's hard structure, skirt, the wave profile and the
    bow clearance. Heights are drawn up-positive; the craft rides its cushion height above the troughs."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    craft = env.dynamics.model.craft
    half = craft.length_m / 2
    x = np.linspace(-1.5 * craft.length_m, 1.5 * craft.length_m, 300)
    eta = env.wave_elevation(x)
    h, theta = env.state[0], env.state[1]
    # Hard-structure underside (up positive): mean clearance above the mean water, minus heave (down).
    x_hull = np.array([-half, env.dynamics.model.craft.bow_x_m])
    z_hull = env.clearance_m - h + x_hull * np.tan(theta)

    fig = Figure(figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI), dpi=DPI)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.08, 0.15, 0.9, 0.75))
    ax.fill_between(x, eta, -3, color="#3b7dd8", alpha=0.6, lw=0)
    ax.plot(x, eta, color="#1d4f91", lw=1.5)
    ax.fill_between(x_hull, z_hull, z_hull + 1.2, color="#555555")
    skirt_x = np.linspace(x_hull[0], x_hull[1], 12)
    skirt_top = env.clearance_m - h + skirt_x * np.tan(theta)
    skirt_bottom = np.maximum(np.interp(skirt_x, x, eta), skirt_top - craft.cushion_height_m - 0.5)
    ax.vlines(skirt_x, skirt_bottom, skirt_top, color="black", lw=1)
    bow_gap = z_hull[1] - np.interp(x_hull[1], x, eta)
    ax.annotate("", xy=(x_hull[1], z_hull[1]), xytext=(x_hull[1], z_hull[1] - bow_gap),
                arrowprops={"arrowstyle": "<->", "color": "red" if bow_gap <= 0 else "green"})
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(-3, 4)
    ax.set_xlabel("x forward of LCG (m)")
    ax.set_ylabel("height (m)")
    title = f"t = {env.time_s:5.2f} s   {env.speed_kn:.0f} kn   bow clearance {bow_gap:+.2f} m"
    ax.set_title(title, fontsize=10)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
