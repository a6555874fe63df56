"""Side view of the craft in its waves as an RGB array, drawn with numpy alone (no plotting library).

The view spans 1.5 craft lengths either side of the reference point (x forward, m) and heights -3 to 4 m
(up positive): sky, the wave profile and the water below it, the hard structure and its skirt, and the
bow clearance (green while clear, red in contact), with the time, speed and clearance as a title.
"""

from __future__ import annotations

import numpy as np

WIDTH_PX, HEIGHT_PX = 640, 320
TITLE_PX = 24
"""Rows above the plot that hold the title."""
Z_RANGE_M = (-3.0, 4.0)
HULL_DEPTH_M = 1.2
"""Drawn height of the hard structure above its underside, m."""

SKY, WATER, SURFACE = (235, 242, 250), (120, 165, 225), (29, 79, 145)
HULL, SKIRT, TEXT, MEAN_WATER = (85, 85, 85), (0, 0, 0), (20, 20, 20), (170, 170, 170)
CLEAR, CONTACT = (0, 150, 0), (210, 0, 0)


def side_view(env) -> np.ndarray:
    """RGB image (HEIGHT_PX, WIDTH_PX, 3) uint8 of a :class:`~aalc_gym.envs.jeffb.JeffBEnv` now. The craft
    rides its cushion height above the troughs; heave is positive down, pitch bow-up."""
    craft = env.dynamics.model.craft
    x_m = np.linspace(-1.5, 1.5, WIDTH_PX) * craft.length_m
    eta_m = env.wave_elevation(x_m)
    h_m, theta_rad = env.state[0], env.state[1]
    stern_m, bow_m = -craft.length_m / 2, craft.bow_x_m
    underside_m = env.clearance_m - h_m + x_m * np.tan(theta_rad)  # hard structure's underside, up positive

    z_top, z_bottom = Z_RANGE_M[1], Z_RANGE_M[0]
    rows = np.arange(HEIGHT_PX - TITLE_PX)
    z_row = z_top - (rows + 0.5) * (z_top - z_bottom) / rows.size  # height of each plot row, m

    plot = np.empty((rows.size, WIDTH_PX, 3), np.uint8)
    plot[:] = SKY
    plot[np.abs(z_row - 0.0) < 0.5 * (z_top - z_bottom) / rows.size] = MEAN_WATER
    plot[z_row[:, None] < eta_m[None, :]] = WATER
    surface = _row(eta_m, z_row)
    for dy in (0, 1):
        plot[np.clip(surface + dy, 0, rows.size - 1), np.arange(WIDTH_PX)] = SURFACE

    on_hull = (x_m >= stern_m) & (x_m <= bow_m)
    hull = on_hull[None, :] & (z_row[:, None] >= underside_m) & (z_row[:, None] <= underside_m + HULL_DEPTH_M)
    plot[hull] = HULL
    skirt_bottom_m = np.maximum(eta_m, underside_m - craft.cushion_height_m - 0.5)
    for col in np.linspace(np.argmax(on_hull), len(on_hull) - 1 - np.argmax(on_hull[::-1]), 12).astype(int):
        plot[_row(underside_m[col], z_row):_row(skirt_bottom_m[col], z_row) + 1, col] = SKIRT

    bow_col = int(np.argmin(np.abs(x_m - bow_m)))
    gap_m = float(underside_m[bow_col] - eta_m[bow_col])
    lo, hi = sorted((_row(underside_m[bow_col], z_row), _row(eta_m[bow_col], z_row)))
    plot[lo:hi + 1, bow_col - 1:bow_col + 2] = CLEAR if gap_m > 0 else CONTACT

    image = np.empty((HEIGHT_PX, WIDTH_PX, 3), np.uint8)
    image[:TITLE_PX] = 255
    image[TITLE_PX:] = plot
    title = f"T = {env.time_s:5.2f} S   {env.speed_kn:.0f} KN   BOW CLEARANCE {gap_m:+.2f} M"
    draw_text(image, title, top=4, left=8)
    return image


def _row(z_m, z_row: np.ndarray):
    """The plot row (int, clipped to the plot) closest to height ``z_m`` (m); ``z_row`` falls linearly."""
    step = z_row[0] - z_row[1]
    return np.clip(np.round((z_row[0] - np.asarray(z_m)) / step), 0, z_row.size - 1).astype(int)


# A 3 x 5 pixel font for the title's characters, drawn at SCALE.
_GLYPHS = {
    "0": "111 101 101 101 111", "1": "010 110 010 010 111", "2": "111 001 111 100 111",
    "3": "111 001 111 001 111", "4": "101 101 111 001 001", "5": "111 100 111 001 111",
    "6": "111 100 111 101 111", "7": "111 001 001 001 001", "8": "111 101 111 101 111",
    "9": "111 101 111 001 111", ".": "000 000 000 000 010", "+": "000 010 111 010 000",
    "-": "000 000 111 000 000", "=": "000 111 000 111 000", " ": "000 000 000 000 000",
    "A": "010 101 111 101 101", "B": "110 101 110 101 110", "C": "011 100 100 100 011",
    "E": "111 100 110 100 111", "K": "101 101 110 101 101", "L": "100 100 100 100 111",
    "M": "101 111 111 101 101", "N": "110 101 101 101 101", "O": "010 101 101 101 010",
    "R": "110 101 110 101 101", "S": "011 100 010 001 110", "T": "111 010 010 010 010",
    "W": "101 101 111 111 101", "D": "110 101 101 101 110", "F": "111 100 110 100 100",
    "G": "011 100 101 101 011", "H": "101 101 111 101 101", "I": "111 010 010 010 111",
    "P": "110 101 110 100 100", "Q": "010 101 101 110 011", "U": "101 101 101 101 111",
    "V": "101 101 101 101 010", "X": "101 101 010 101 101", "Y": "101 101 010 010 010",
    ":": "000 010 000 010 000", "_": "000 000 000 000 111", "/": "001 001 010 100 100",
}
SCALE = 3


def draw_text(image: np.ndarray, text: str, top: int, left: int) -> None:
    """Draw ``text`` into ``image`` in place (upper case; characters outside the small font are skipped)."""
    for i, char in enumerate(text.upper()):
        if char not in _GLYPHS:
            continue
        bits = np.array([[c == "1" for c in row] for row in _GLYPHS[char].split()])
        mask = np.kron(bits, np.ones((SCALE, SCALE), bool))
        x0 = left + i * 4 * SCALE
        if x0 + mask.shape[1] > image.shape[1]:
            break
        image[top:top + mask.shape[0], x0:x0 + mask.shape[1]][mask] = TEXT
