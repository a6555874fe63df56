"""``python -m aalc_gym demo``: the passive craft and a trained policy in the same waves, within a minute.

One episode of one Table 2 condition (30 kn, sea state 3 by default), the same seed for both controllers:
prints and writes the table of significant values (``demo.md``) and an animation with the passive craft
above and the policy below (``demo.gif``, every fourth step, played at sea-time speed).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from aalc_gym.validation import integer, real

from .cli import checked

DEMO_SEED = 2_000_000
"""Seed of the demo episode (apart from training, evaluation and comparison seeds)."""
FRAME_EVERY = 4
"""Steps between animation frames."""
MAX_DEMO_S = 60.0
"""Longest demo episode, s of sea time: one episode of the comparison, an animation of 300 frames."""


def demo_seconds(value: float) -> float:
    """``--seconds``: at least the comparison's shortest sea time, at most :data:`MAX_DEMO_S`."""
    from .evaluation.comparison import MIN_SEA_TIME_S

    return real("--seconds", value, MIN_SEA_TIME_S, MAX_DEMO_S, unit="s")


def add_demo(subparsers) -> None:
    p = subparsers.add_parser(
        "demo", help="passive craft vs the shipped policy in one episode: a table and an animated GIF",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run", metavar="DIR", help="run folder of the policy, any algorithm, train.py's or rl-zoo3's "
                   "layout (default: the shipped policy)")
    p.add_argument("--algo", help="the run's algorithm (default: read from the folder)")
    p.add_argument("--trust-pickle", action="store_true",
                   help="also open a run folder of pickles (SB3's model.zip, rl-zoo3's): unpickling runs any code a "
                   "file carries, so only for files whose source you trust")
    p.add_argument("--row", type=checked(lambda v: integer("--row", v, 1, 5)), default=2,
                   help="Table 2 row of the condition, 1 to 5 (default: 2)")
    p.add_argument("--seconds", type=checked(demo_seconds),
                   default=20.0, help="episode length, s of sea time (default: 20)")
    p.add_argument("--seed", type=checked(lambda v: integer("--seed", v, 0, 2**31 - 1)), default=DEMO_SEED,
                   help="episode seed (default: %(default)s)")
    p.add_argument("--out", default="reports/demo", help="output folder (default: %(default)s)")
    p.set_defaults(func=run_demo, parser=p)


def run_demo(args: argparse.Namespace) -> str:
    from .cli.evaluate import output_folder
    from .common.files import staged_files
    from .controllers.controller import Passive
    from .controllers.policy import PRETRAINED_DIR, SB3Policy
    from .evaluation.comparison import check_learned, compare
    from .evaluation.reports import to_markdown
    from .evaluation.rollouts import table2_conditions
    from .runs.run_layouts import algo_key

    start = time.perf_counter()
    out = output_folder(args)
    condition = table2_conditions()[args.row - 1]
    run = args.run or PRETRAINED_DIR
    try:
        policy = SB3Policy.from_run(run, args.algo, trust_pickle=args.trust_pickle)
        check_learned(policy)
    except (OSError, ValueError) as err:  # a folder that cannot be opened, or pickles not trusted
        args.parser.error(str(err))
    policy.name = algo_key(policy.algorithm)
    controllers = [Passive(), policy]
    comp = compare(controllers, [condition], sea_time_s=args.seconds, first_seed=args.seed)
    table = (f"One {args.seconds:g} s episode (seed {args.seed}), {condition.label}: significant values (4 sigma), "
             f"in brackets the change vs passive.\n\n" + to_markdown(comp))
    frames = [np.concatenate(pair, axis=0) for pair in zip(*(episode_frames(c, condition, args.seconds, args.seed)
                                                               for c in controllers), strict=True)]
    with staged_files(out) as stage:  # written together, never through a link
        (stage / "demo.md").write_text(table)
        write_gif(frames, stage / "demo.gif", FRAME_EVERY * comp.dt_s)
    print(table)
    print(f"wrote {out / 'demo.md'} and {out / 'demo.gif'} ({len(frames)} frames) in "
          f"{time.perf_counter() - start:.0f} s")
    return table


def episode_frames(controller, condition, seconds: float, seed: int) -> list[np.ndarray]:
    """Rendered frames (every FRAME_EVERY steps) of ``controller``'s episode, labelled with its name."""
    import gymnasium as gym

    from aalc_gym.envs.render import draw_text

    from .evaluation.rollouts import ENV_ID, episode_kwargs

    env = gym.make(ENV_ID, render_mode="rgb_array", **episode_kwargs(seconds, controller.env_kwargs))
    obs, _ = env.reset(seed=seed, options=condition.reset_options)
    controller.reset(env)
    frames, step, done = [], 0, False
    while not done:
        if step % FRAME_EVERY == 0:
            frame = np.asarray(env.render())
            label_px = 4 * 3 * len(controller.name)  # the font's 4-column advance at scale 3
            draw_text(frame, controller.name, top=frame.shape[0] - 22, left=frame.shape[1] - label_px - 8)
            frames.append(frame)
        obs, _, terminated, truncated, _ = env.step(controller.act(obs, env))
        done, step = terminated or truncated, step + 1
    env.close()
    return frames


def write_gif(frames: list[np.ndarray], path: Path, frame_s: float) -> Path:
    """An animated GIF of ``frames`` (RGB uint8), ``frame_s`` seconds each, looping (needs Pillow)."""
    from PIL import Image

    images = [Image.fromarray(f).quantize(colors=16, method=Image.Quantize.MEDIANCUT) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(round(1000 * frame_s)), loop=0,
                   optimize=True)
    return path
