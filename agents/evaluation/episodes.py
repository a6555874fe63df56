"""The comparison's per-episode rows (``episodes.csv`` of ``evaluate.py compare``): one per controller, condition
and episode seed, with what made it (the env id and version, the plant, the versions of the package and of
its numerical libraries, the training seed of a learned entry) and what it measured.

Columns (costs are means per step, dimensionless: about 1 for the passive craft, docs/environment.md):

- ``env_id``, ``env_version`` (the id's ``vN``), ``plant`` (:mod:`agents.common.plants`) and ``plant_kwargs`` (JSON);
- ``aalc_gym_version``, ``numpy_version``, ``scipy_version``, ``gymnasium_version``,
  ``stable_baselines3_version``, ``torch_version`` (empty if not installed);
- ``controller``, ``training_seed`` (empty for an entry that was not trained, the classical designs and the
  bound, or whose run folder does not record its seed);
- the condition: ``row``, ``speed_kn`` (kn), ``hs_m`` (m), ``tp_s`` (s), ``loading``; ``episode_seed``;
- ``j``: the cost, minus the reward per step (all its terms); ``j_quad``: without the contact term;
  ``j_passive`` and ``j_bound``: the passive craft's and the clairvoyant bound's ``j_quad`` on the same waves;
  ``bns``: the bound-normalised score (j_passive - j_quad) / (j_passive - j_bound) (:mod:`aalc_gym.score`);
  the last two empty without the bound;
- ``contact_fraction``: the share of steps with the bow in the water; ``rms_command``: the RMS of the
  normalised compartment commands (1 = dp_max on every compartment all the time).

Floats are written as Python's ``repr``, which reads back to the same float, so ``bns`` recomputes exactly.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterator, Mapping
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

import aalc_gym

from ..common.files import read_text

if TYPE_CHECKING:
    from .comparison import Comparison

FILE = "episodes.csv"

LIBRARIES = {"numpy": "numpy", "scipy": "scipy", "gymnasium": "gymnasium",
             "stable_baselines3": "stable-baselines3", "torch": "torch"}
"""Column prefix -> distribution name of the libraries whose versions each row records."""

COLUMNS = ("env_id", "env_version", "plant", "plant_kwargs", "aalc_gym_version",
           *(f"{name}_version" for name in LIBRARIES), "controller", "training_seed", "row", "speed_kn", "hs_m",
           "tp_s", "loading", "episode_seed", "j", "j_quad", "j_passive", "j_bound", "bns", "contact_fraction",
           "rms_command")

MAX_BYTES = 64 * 2**20
"""Largest ``episodes.csv`` read (a row is about 400 bytes: 160 000 rows)."""
MAX_FIELD_CHARS = 4096
"""Longest field of an ``episodes.csv`` read (the longest written, ``plant_kwargs``, is some 200 characters)."""


def versions() -> dict[str, str]:
    """The ``*_version`` columns: the package's and each library's installed version ('' if absent)."""
    out = {"aalc_gym_version": aalc_gym.__version__}
    for column, dist in LIBRARIES.items():
        try:
            out[f"{column}_version"] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[f"{column}_version"] = ""
    return out


def episode_rows(comp: Comparison) -> list[dict[str, str]]:
    """One row per controller, condition and episode seed of ``comp``, as :data:`COLUMNS` strings."""
    from .comparison import episode_scores
    from .rollouts import ENV_ID

    common = {"env_id": ENV_ID, "env_version": ENV_ID.rsplit("-", 1)[1], "plant": comp.plant,
              "plant_kwargs": json.dumps(comp.plant_kwargs, sort_keys=True), **versions()}
    rows = []
    for i, cond in enumerate(comp.conditions):
        records = comp.records[i]
        bound = records["clairvoyant"].episode_quadratic_costs() if "clairvoyant" in records else None
        passive = records["passive"].episode_quadratic_costs()
        for name in comp.controllers:
            rec = records[name]
            steps = rec.episode_steps
            cost, quad = rec.cost.reshape(-1, steps).mean(axis=1), rec.episode_quadratic_costs()
            contact = rec.contact.reshape(-1, steps).mean(axis=1)
            rms = np.sqrt(np.mean(rec.command.reshape(-1, steps, rec.command.shape[-1]) ** 2, axis=(1, 2)))
            scores = episode_scores(records, name)
            seed = comp.training_seeds.get(name)
            for k, episode_seed in enumerate(comp.seeds):
                rows.append({**common, "controller": name, "training_seed": "" if seed is None else str(seed),
                             "row": str(cond.row), "speed_kn": repr(cond.speed_kn), "hs_m": repr(cond.hs_m),
                             "tp_s": repr(cond.tp_s), "loading": cond.condition, "episode_seed": str(episode_seed),
                             "j": repr(float(cost[k])), "j_quad": repr(float(quad[k])),
                             "j_passive": repr(float(passive[k])),
                             "j_bound": "" if bound is None else repr(float(bound[k])),
                             "bns": "" if scores is None else repr(float(scores[k])),
                             "contact_fraction": repr(float(contact[k])), "rms_command": repr(float(rms[k]))})
    return rows


def write_episodes(comp: Comparison, path: str | Path) -> None:
    """``comp``'s :func:`episode_rows` as a CSV file at ``path``, headed by :data:`COLUMNS`."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS)
        writer.writeheader()
        writer.writerows(episode_rows(comp))


def read_episodes(path: str | Path) -> list[dict[str, str]]:
    """The rows of an ``episodes.csv``, column -> text (:func:`iter_episodes`, all of them)."""
    return list(iter_episodes(path))


def iter_episodes(path: str | Path) -> Iterator[dict[str, str]]:
    """The rows of an ``episodes.csv`` (a regular file of at most :data:`MAX_BYTES`), column -> text, one at a
    time (what a reader keeps of them is its own); ValueError for a file without the :data:`COLUMNS` header, with
    a row of another length, a field longer than :data:`MAX_FIELD_CHARS` or text the csv module cannot read."""
    reader = csv.reader(_lines(read_text(path, MAX_BYTES)))
    try:
        header = next(reader, None)
        if header is None or tuple(header) != COLUMNS:
            raise ValueError(f"{path}: not an {FILE} of this version: the header must be {', '.join(COLUMNS)}")
        for fields in reader:
            line = reader.line_num
            if len(fields) != len(COLUMNS):
                raise ValueError(f"{path}, line {line}: {len(fields)} fields, the header has {len(COLUMNS)}")
            longest = max(map(len, fields))
            if longest > MAX_FIELD_CHARS:
                raise ValueError(f"{path}, line {line}: a field of {longest} characters, more than the "
                                 f"{MAX_FIELD_CHARS} a field may have")
            yield dict(zip(COLUMNS, fields, strict=True))
    except csv.Error as err:  # a field above the csv module's limit, a NUL byte, ...
        raise ValueError(f"{path}, line {reader.line_num}: not CSV ({err})") from None


def _lines(text: str) -> Iterator[str]:
    """The lines of ``text`` with their ends (as a file opened with ``newline=""`` gives them), one at a time."""
    start = 0
    while start < len(text):
        end = text.find("\n", start)
        end = len(text) if end < 0 else end + 1
        yield text[start:end]
        start = end


def condition_label(row: Mapping[str, str]) -> str:
    """A row's condition, e.g. ``row 3: 30 kn Hs 1.98 m Tp 7.02 s design``."""
    return (f"row {row['row']}: {float(row['speed_kn']):g} kn Hs {float(row['hs_m']):g} m "
            f"Tp {float(row['tp_s']):.2f} s {row['loading']}")
