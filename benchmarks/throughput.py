"""Throughput benchmark: the JEFF(B) env against Gymnasium's own envs, in one run on this machine.

    python benchmarks/throughput.py                       # prints the figures
    python benchmarks/throughput.py --json throughput.json --repeats 5
    python benchmarks/throughput.py --profile             # where a step's time goes: the top cProfile entries

Measures, over whole episodes with their resets inside the timed loops (a 60-s JeffB episode is 1200 steps,
each episode's waves synthesised at its reset):

* single-env steps/s of ``aalc_gym/JeffB-v1`` and of ``Pendulum-v1`` through ``gymnasium.make`` (default
  wrappers), episodes reset when truncated;
* native vector env-steps/s of ``aalc_gym/JeffB-v1`` at N = 1, 64, 1024, 4096 and of ``CartPole-v1`` at
  N = 4096 (``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``, autoreset). JeffB counts
  transitions only (its autoreset steps are timed, not counted); CartPole counts N per step, as usual;
* the same vector env on the vent valves at N = 4096, beside the ideal actuator's: ``aalc_gym/JeffBValve-v1``
  (the linear valve) and ``aalc_gym/JeffBValveNonlinear-v1`` (the orifice valve, its ODE integrated per step);
* ``aalc_gym/JeffBTrain-v1`` (the training id: speeds, conditions and seas drawn, 600-step episodes) as a
  vector env at N = 4096 over whole episodes: env-steps/s with its autoresets (each sub-env's episode set-up
  built at the reset, in one batch) beside the same steps alone, and CartPole-v1's with its own autoresets;
  the same with ``setup_bank`` 256 and 1024 (each reset picks a set-up from a bank built once, and draws fresh
  phases and sensor errors: the resets are the wave synthesis);
* the JAX backend (``aalc_gym.envs.jax_env``, the ``jax`` extra) of ``aalc_gym/JeffBTrain-v1`` at
  N = 1024, 4096, 16384, 65536 sub-envs (``--jax-sizes``), its episodes' resets inside the timed call (the
  set-up's draw from a bank of 256, the wave phases, the records' synthesis by FFT, then 600 steps, all in
  one compiled function; the whole observation and reward consumed), beside the numpy vector env's rate with
  its autoresets and CartPole-v1's, with its compile seconds. XLA runs one device of one thread per core
  (:data:`XLA_PER_CORE`, the sub-envs split between the devices) unless ``XLA_FLAGS`` is set; the same run at
  N = 4096 under the per-core flags and XLA's default threads (one device, Eigen's thread pool) follow, in
  subprocesses alternated; and ``jax_env.JaxVectorEnv`` (Gymnasium's vector API over the JAX env: numpy
  in and out at every step) at N = 4096 with its autoresets;
* the median of ``--resets`` single-env resets (``gymnasium.make``) of every id, ms;
* the memory of a JeffB sub-env's episode arrays (wave record, state, constants), bytes.

``--autoreset`` times the training id's vector env, CartPole-v1's and the reset medians alone; ``--jax`` the JAX
env beside the training id's numpy vector env and CartPole-v1's alone.

On a machine with a GPU (``pip install "jax[cuda12]"`` beside the ``jax`` extra), ``--gpu`` times the JAX env
there alone, at N = 4096 .. 262144 (``--jax-sizes``), its resets vmapped over all sub-envs at once::

    python benchmarks/throughput.py --gpu --jax-sizes 4096,16384,65536,262144

Each figure is the best of ``--repeats`` timed runs (each run printed), the usual convention for timings on a
shared machine: other load only ever slows a run down. The runs are interleaved round by round, so that the
two sides of a ratio meet the same load; the load average is printed with the figures.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import subprocess
import sys
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import aalc_gym  # noqa: F401  (registers the ids)
from aalc_gym.envs import ENV_IDS
from agents.common.progress import ProgressLog

JEFFB = "aalc_gym/JeffB-v1"
TRAIN = "aalc_gym/JeffBTrain-v1"
VALVE_IDS = ("aalc_gym/JeffBValve-v1", "aalc_gym/JeffBValveNonlinear-v1")
VECTOR_SIZES = (1, 64, 1024, 4096)
CARTPOLE_ENVS = 4096
SETUP_BANKS = (256, 1024)
"""The ``setup_bank`` sizes the training id's vector env is timed with beside its set-ups built at each reset."""
JAX_SIZES = (1024, 4096, 16384, 65536)
JAX_BANK = 256
"""Episode set-ups of the JAX env's bank (drawn by the numpy env once, before the timings)."""
XLA_PER_CORE = (f"--xla_force_host_platform_device_count={os.cpu_count()} --xla_cpu_multi_thread_eigen=false "
                "intra_op_parallelism_threads=1")
"""XLA_FLAGS of the JAX env's runs on the CPU: one device per core, each one thread."""
XLA_DEFAULT = "--xla_cpu_multi_thread_eigen=true"
"""XLA_FLAGS of the comparison run: XLA's default (one device, Eigen's thread pool)."""


def best_rates(runs: dict[str, Callable[[], tuple[int, float]]], repeats: int) -> dict[str, float]:
    """Best steps/s of each run (returning steps and seconds) over ``repeats`` rounds; a round calls every
    run once, so that a comparison's two sides meet the same machine load. Prints every run, and progress lines
    between the timed runs."""
    rates: dict[str, list[float]] = {label: [] for label in runs}
    progress = ProgressLog("throughput", repeats * len(runs), "runs")
    for round_ in range(repeats):
        for label, run in runs.items():
            steps, seconds = run()
            rates[label].append(steps / seconds)
            progress.advance(note=f"round {round_ + 1}/{repeats} {label}")
    for label, values in rates.items():
        print(f"  {label:36s} " + "  ".join(f"{r:12,.0f}" for r in values) + "   steps/s")
    return {label: max(values) for label, values in rates.items()}


def single_env(env_id: str, steps: int) -> Callable[[], tuple[int, float]]:
    """Steps of one env through gymnasium.make, resetting at episode ends (inside the timed loop)."""
    env = gym.make(env_id)
    action = env.action_space.sample()
    env.reset(seed=0)

    def run() -> tuple[int, float]:
        start = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return steps, time.perf_counter() - start

    return run


def vector_env(env_id: str, num_envs: int, batch_steps: int, action) -> Callable[[], tuple[int, float]]:
    """Batch steps of a native vector env (autoreset inside the timed loop); returns env-steps."""
    envs = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    envs.reset(seed=0)

    def run() -> tuple[int, float]:
        start = time.perf_counter()
        for _ in range(batch_steps):
            envs.step(action)
        return batch_steps * num_envs, time.perf_counter() - start

    run.envs = envs
    return run


def jeffb_vector(num_envs: int, episodes: int, env_id: str = JEFFB) -> Callable[[], tuple[int, float]]:
    """JeffB vector env over whole episodes: max_steps transitions + 1 autoreset step each (timed, not
    counted)."""
    probe = gym.make(env_id).unwrapped
    action = np.tile(probe.action_space.sample(), (num_envs, 1))
    max_steps = probe.max_steps
    run = vector_env(env_id, num_envs, episodes * (max_steps + 1), action)

    def transitions() -> tuple[int, float]:
        _, seconds = run()
        return episodes * max_steps * num_envs, seconds

    transitions.envs = run.envs
    return transitions


def train_vector(num_envs: int, episodes: int, env_id: str = TRAIN, **kwargs) -> Callable[[], tuple[int, float]]:
    """A vector env over whole episodes of its id's length, each ended by its autoreset step (drawn speeds,
    conditions and seas: every sub-env's set-up built at the reset, or drawn from a ``setup_bank`` in ``kwargs``);
    returns the transitions and the seconds of the steps and autoresets together, and keeps the seconds of the
    steps alone in ``run.step_seconds``."""
    probe = gym.make(env_id).unwrapped
    action = np.tile(probe.action_space.sample(), (num_envs, 1))
    max_steps = probe.max_steps
    envs = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    envs.reset(seed=0)

    def run() -> tuple[int, float]:
        stepping = resetting = 0.0
        for _ in range(episodes):
            start = time.perf_counter()
            for _ in range(max_steps):
                envs.step(action)
            ended = time.perf_counter()
            envs.step(action)  # the autoreset
            stepping, resetting = stepping + ended - start, resetting + time.perf_counter() - ended
        run.step_seconds.append(stepping)
        return episodes * max_steps * num_envs, stepping + resetting

    run.step_seconds = []
    run.transitions = episodes * max_steps * num_envs
    return run


def jax_vector(num_envs: int, episodes: int, env_id: str = TRAIN) -> Callable[[], tuple[int, float]]:
    """The JAX env of ``env_id`` over ``num_envs`` sub-envs split between JAX's devices, ``episodes`` whole episodes
    per timed call, each reset (its set-up drawn from the bank, its wave record synthesised: in batches of 64 on a
    CPU, all at once on a GPU) and stepped under a constant action in one compiled function that sums the
    observations and rewards; returns the transitions and seconds, and keeps the first call's seconds (compile
    included) in ``run.compile_s``."""
    os.environ.setdefault("XLA_FLAGS", XLA_PER_CORE)  # before jax starts
    import jax
    import jax.numpy as jnp

    from aalc_gym.envs import jax_env

    params = jax_env.make_params(env_id, bank_size=JAX_BANK, seed=0)
    devices = jax.local_devices()
    n_devices = len(devices) if num_envs % len(devices) == 0 else 1
    per_device = num_envs // n_devices
    action = jnp.zeros((per_device, params.n_u))
    step = jax.vmap(jax_env.step, (0, 0, 0, None))
    if jax.default_backend() == "cpu":
        reset = jax_env.reset_batch
    else:
        reset = jax.vmap(jax_env.reset, (0, None))

    def episode(total, key):
        reset_key, step_key = jax.random.split(key)
        obs, state = reset(jax.random.split(reset_key, per_device), params)

        def one(carry, key):
            state, total = carry
            obs, state, reward, _, _ = step(jax.random.split(key, per_device), state, action, params)
            return (state, total + reward.sum() + obs.sum()), None

        (_, total), _ = jax.lax.scan(one, (state, total + obs.sum()), jax.random.split(step_key, params.max_steps))
        return total, None

    run_episodes = jax.pmap(lambda key: jax.lax.scan(episode, 0.0, jax.random.split(key, episodes))[0],
                            devices=devices[:n_devices])
    calls = [0]

    def run() -> tuple[int, float]:
        calls[0] += 1
        start = time.perf_counter()
        run_episodes(jax.random.split(jax.random.key(calls[0]), n_devices)).block_until_ready()
        return episodes * params.max_steps * num_envs, time.perf_counter() - start

    _, run.compile_s = run()
    run.devices = f"{n_devices} {jax.default_backend()} device{'s' if n_devices > 1 else ''}"
    return run


def jax_gym_vector(num_envs: int, episodes: int, env_id: str = TRAIN) -> Callable[[], tuple[int, float]]:
    """The Gymnasium vector env over the JAX functions (``jax_env.JaxVectorEnv``) of ``env_id``: ``episodes`` whole
    episodes per run, each ended by its autoreset step, numpy actions in and observations out at every step, as
    :func:`train_vector` runs the numpy vector env."""
    os.environ.setdefault("XLA_FLAGS", XLA_PER_CORE)  # before jax starts
    from aalc_gym.envs import jax_env

    envs = jax_env.JaxVectorEnv(env_id, num_envs, bank_size=JAX_BANK)
    action = np.tile(envs.single_action_space.sample(), (num_envs, 1))
    max_steps = envs.params.max_steps
    envs.reset(seed=0)
    for _ in range(max_steps + 1):  # compiled
        envs.step(action)

    def run() -> tuple[int, float]:
        start = time.perf_counter()
        for _ in range(episodes * (max_steps + 1)):
            envs.step(action)
        return episodes * max_steps * num_envs, time.perf_counter() - start

    return run


def jax_thread_rates(num_envs: int, rounds: int) -> dict[str, float]:
    """The best env-steps/s of :func:`jax_vector` at ``num_envs`` under :data:`XLA_PER_CORE` and under XLA's
    default threads (:data:`XLA_DEFAULT`), each a subprocess (XLA reads its flags once) of two timed runs, the two
    alternated over ``rounds`` rounds so that they meet the same load."""
    here = os.path.dirname(os.path.abspath(__file__))
    code = (f"import sys; sys.path[:0] = {[here, os.path.dirname(here)]!r}; import throughput as t; "
            f"run = t.jax_vector({num_envs}, 1); print(max(s / sec for s, sec in (run(), run())))")
    rates: dict[str, list[float]] = {XLA_PER_CORE: [], XLA_DEFAULT: []}
    for _ in range(rounds):
        for flags, values in rates.items():
            out = subprocess.run([sys.executable, "-c", code], env={**os.environ, "XLA_FLAGS": flags},
                                 capture_output=True, text=True, check=True).stdout
            values.append(float(out.split()[-1]))
    return {flags: max(values) for flags, values in rates.items()}


def reset_medians(env_ids: tuple[str, ...], resets: int) -> dict[str, float]:
    """The median seconds of ``resets`` resets of a single env of each id (``gymnasium.make``; after a first
    seeded reset), printed in ms."""
    medians = {}
    for env_id in env_ids:
        env = gym.make(env_id)
        env.reset(seed=0)
        seconds = []
        for _ in range(resets):
            start = time.perf_counter()
            env.reset()
            seconds.append(time.perf_counter() - start)
        medians[env_id] = float(np.median(seconds))
        print(f"  reset {env_id:36s} median {medians[env_id] * 1e3:8.3f} ms of {resets}")
    return medians


def profile(runs: dict[str, tuple[Callable[[], tuple[int, float]], int]], top: int) -> None:
    """Print the ``top`` functions by own time of one (untimed) call of each run (after a warm-up call), per
    step: each run is given with its env-steps per step (1, or N for a vector env). cProfile's own overhead per
    call inflates the small calls, so the figures rank the costs rather than time the step (the figures do)."""
    for label, (run, envs_per_step) in runs.items():
        run()
        profiler = cProfile.Profile()
        counted, _ = profiler.runcall(run)
        steps = counted / envs_per_step
        stats = pstats.Stats(profiler).stats  # (file, line, name): (primitive calls, calls, own s, cumulative s, .)
        total_s = sum(entry[2] for entry in stats.values())
        print(f"\n== {label}: {total_s / steps * 1e6:.1f} us per step under cProfile; top {top} by own time")
        print(f"{'own us':>8s} {'cum us':>8s} {'calls':>6s}  function (per step)")
        for (path, line, name), (_, calls, own_s, cumulative_s, _) in sorted(
                stats.items(), key=lambda item: item[1][2], reverse=True)[:top]:
            where = f"{os.path.basename(path)}:{line}({name})" if line else name
            print(f"{own_s / steps * 1e6:8.2f} {cumulative_s / steps * 1e6:8.2f} {calls / steps:6.2f}  {where}")


def autoreset_figures(args) -> None:
    """Print (and with ``--json`` write) the training id's vector env with and without its autoresets beside
    CartPole-v1's, and the single-env reset medians."""
    n = VECTOR_SIZES[-1]
    train = train_vector(n, 1)
    runs = {f"JeffBTrain-v1 vector N={n} autoreset": train, **bank_runs(n),
            f"CartPole-v1 vector N={CARTPOLE_ENVS}": vector_env("CartPole-v1", CARTPOLE_ENVS, 1000,
                                                                 np.arange(CARTPOLE_ENVS) % 2)}
    rates = best_rates(runs, args.repeats)
    print("single-env resets:")
    medians = reset_medians(ENV_IDS, args.resets)
    load = os.getloadavg()[0]
    figures = {"train_vector_4096_autoreset_steps_per_s": rates[f"JeffBTrain-v1 vector N={n} autoreset"],
               "train_vector_4096_step_only_steps_per_s": train.transitions / min(train.step_seconds),
               **bank_figures(rates, n),
               "cartpole_vector_4096_steps_per_s": rates[f"CartPole-v1 vector N={CARTPOLE_ENVS}"],
               "reset_median_s": medians, "load_average_1min_after": load, "repeats": args.repeats}
    print(f"JeffBTrain-v1 vector N={n}: {figures['train_vector_4096_autoreset_steps_per_s']:,.0f} env-steps/s with "
          f"its autoresets, {figures['train_vector_4096_step_only_steps_per_s']:,.0f} steps alone; CartPole-v1 "
          f"{figures['cartpole_vector_4096_steps_per_s']:,.0f} with its own; load average {load:.2f} after")
    print_bank(figures)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=2)


def bank_runs(num_envs: int) -> dict[str, Callable[[], tuple[int, float]]]:
    """The training id's vector env with its autoresets drawing from a bank of each of :data:`SETUP_BANKS`
    set-ups."""
    return {f"JeffBTrain-v1 vector N={num_envs} autoreset, setup_bank {b}": train_vector(num_envs, 1, setup_bank=b)
            for b in SETUP_BANKS}


def bank_figures(rates: dict[str, float], num_envs: int) -> dict[str, dict[str, float]]:
    return {"train_vector_4096_autoreset_bank_steps_per_s": {
        str(b): rates[f"JeffBTrain-v1 vector N={num_envs} autoreset, setup_bank {b}"] for b in SETUP_BANKS}}


def print_bank(figures: dict) -> None:
    for bank, rate in figures["train_vector_4096_autoreset_bank_steps_per_s"].items():
        print(f"  with setup_bank {bank}: {rate:,.0f} env-steps/s with its autoresets "
              f"({rate / figures['train_vector_4096_autoreset_steps_per_s']:.2f} x the set-ups built at each reset)")


def jax_runs(sizes: list[int]) -> dict[str, Callable[[], tuple[int, float]]]:
    """The JAX env's runs at each size, and its Gymnasium vector env's at N = 4096, labelled for
    :func:`jax_figures`."""
    runs = {f"JeffBTrain-v1 JAX N={n} with resets": jax_vector(n, 1) for n in sizes}
    if 4096 in sizes:
        runs["JeffBTrain-v1 JaxVectorEnv N=4096 autoreset"] = jax_gym_vector(4096, 1)
    return runs


def jax_figures(runs: dict, rates: dict[str, float], train_rate: float | None, cartpole: float | None,
                repeats: int) -> dict:
    """Print the JAX env's env-steps/s with its resets (``runs`` of :func:`jax_runs`, timed in ``rates`` with the
    others) beside the numpy vector env's with its autoresets and CartPole-v1's (None: not run), and on a CPU the
    run at N = 4096 under XLA's default threads; return the figures."""
    labels = {label.split("N=")[1].split()[0]: label for label in runs if " JAX " in label}
    jax_rates = {n: rates[label] for n, label in labels.items()}
    compile_s = {n: runs[label].compile_s for n, label in labels.items()}
    devices = {n: runs[label].devices for n, label in labels.items()}
    print(f"JAX env (XLA_FLAGS={os.environ.get('XLA_FLAGS', '')!r}), JeffBTrain-v1, resets included, "
          f"bank of {JAX_BANK} set-ups:")
    for n, rate in jax_rates.items():
        print(f"  N={n:<6s} {rate:14,.0f} env-steps/s on {devices[n]} (first call, compile included: "
              f"{compile_s[n]:.1f} s)")
    figures = {"jax_train_steps_per_s": jax_rates, "jax_compile_s": compile_s, "jax_devices": devices,
               "jax_bank_size": JAX_BANK, "xla_flags": os.environ.get("XLA_FLAGS", "")}
    gym_vector = rates.get("JeffBTrain-v1 JaxVectorEnv N=4096 autoreset")
    if gym_vector is not None:
        print(f"  N=4096  {gym_vector:14,.0f} env-steps/s through jax_env.JaxVectorEnv (Gymnasium's vector API: "
              f"numpy in and out at every step, its autoresets)")
        figures["jax_gym_vector_4096_steps_per_s"] = gym_vector
    if "4096" in jax_rates and train_rate is not None and cartpole is not None:
        print(f"  N=4096  {jax_rates['4096'] / train_rate:.2f} x the numpy vector env with its autoresets "
              f"({train_rate:,.0f}), {jax_rates['4096'] / cartpole:.2f} x CartPole-v1 native vector N=4096 "
              f"({cartpole:,.0f})")
        if gym_vector is not None:
            print(f"  N=4096  JaxVectorEnv {gym_vector / train_rate:.2f} x the numpy vector env with its autoresets")
        threads = jax_thread_rates(4096, repeats)
        per_core, default = threads[XLA_PER_CORE], threads[XLA_DEFAULT]
        print(f"  N=4096  XLA's threads, subprocesses alternated after the rounds: one single-threaded device per "
              f"core {per_core:,.0f}, XLA's default ({XLA_DEFAULT!r}) {default:,.0f} env-steps/s: "
              f"{per_core / default:.2f} x")
        figures["jax_train_4096_threads_steps_per_s"] = {"per_core": per_core, "default": default}
    return figures


def gpu_figures(args, sizes: list[int]) -> None:
    """Print (and with ``--json`` write) the JAX env's figures on JAX's GPU alone."""
    import jax

    if jax.default_backend() != "gpu":
        raise SystemExit(f"--gpu: JAX's backend is {jax.default_backend()!r}, no GPU (pip install 'jax[cuda12]')")
    print(f"GPU: {jax.devices()[0].device_kind}")
    runs = jax_runs(sizes)
    figures = jax_figures(runs, best_rates(runs, args.repeats), None, None, args.repeats)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({**figures, "gpu": jax.devices()[0].device_kind, "repeats": args.repeats}, f, indent=2)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--json", metavar="PATH", help="also write the figures to PATH")
    p.add_argument("--repeats", type=int, default=3, help="timed runs per figure, best kept (default: %(default)s)")
    p.add_argument("--single-episodes", type=int, default=10, help="JeffB episodes per single-env run")
    p.add_argument("--resets", type=int, default=100,
                   help="single-env resets per id for the median (default: %(default)s)")
    p.add_argument("--autoreset", action="store_true",
                   help="only the training id's autoreset figures beside CartPole-v1's, and the reset medians")
    p.add_argument("--jax", action="store_true",
                   help="only the JAX env's figures beside the training id's numpy vector env and CartPole-v1's")
    p.add_argument("--no-jax", action="store_true", help="leave the JAX env out (without the jax extra)")
    p.add_argument("--gpu", action="store_true", help="only the JAX env, on JAX's GPU (jax[cuda12] installed)")
    p.add_argument("--jax-sizes", default=",".join(map(str, JAX_SIZES)),
                   help="sub-envs of the JAX env's runs, comma-separated (default: %(default)s)")
    p.add_argument("--profile", action="store_true",
                   help="instead of the figures, profile one single-env run and one vector run at N=4096")
    p.add_argument("--top", type=int, default=15, help="entries printed per profile (default: %(default)s)")
    args = p.parse_args(argv)
    if args.profile:
        max_steps = gym.make(JEFFB).unwrapped.max_steps
        n = VECTOR_SIZES[-1]
        profile({"JeffB-v1 single (make)": (single_env(JEFFB, 2 * max_steps), 1),
                 f"JeffB-v1 vector N={n}": (jeffb_vector(n, 1), n)}, args.top)
        return

    load_before = os.getloadavg()
    print(f"{os.cpu_count()} CPUs, load average {load_before[0]:.2f} (1 min) before the runs")
    if args.autoreset:
        autoreset_figures(args)
        return
    jax_sizes = [] if args.no_jax else [int(n) for n in args.jax_sizes.split(",")]
    if args.gpu:
        gpu_figures(args, jax_sizes)
        return
    if args.jax:
        n = VECTOR_SIZES[-1]
        runs = jax_runs(jax_sizes)
        train = runs[f"JeffBTrain-v1 vector N={n} autoreset"] = train_vector(n, 1)
        runs[f"CartPole-v1 vector N={CARTPOLE_ENVS}"] = vector_env("CartPole-v1", CARTPOLE_ENVS, 1000,
                                                                   np.arange(CARTPOLE_ENVS) % 2)
        rates = best_rates(runs, args.repeats)
        figures = jax_figures(runs, rates, rates[f"JeffBTrain-v1 vector N={n} autoreset"],
                              rates[f"CartPole-v1 vector N={CARTPOLE_ENVS}"], args.repeats)
        figures["train_vector_4096_autoreset_steps_per_s"] = rates[f"JeffBTrain-v1 vector N={n} autoreset"]
        figures["train_vector_4096_step_only_steps_per_s"] = train.transitions / min(train.step_seconds)
        figures["cartpole_vector_4096_steps_per_s"] = rates[f"CartPole-v1 vector N={CARTPOLE_ENVS}"]
        load = os.getloadavg()[0]
        print(f"load average    {load_before[0]:.2f} -> {load:.2f} (1 min) on {os.cpu_count()} CPUs")
        if args.json:
            with open(args.json, "w") as f:
                json.dump({**figures, "load_average_1min": [load_before[0], load], "repeats": args.repeats}, f,
                          indent=2)
        return
    max_steps = gym.make(JEFFB).unwrapped.max_steps
    single_steps = args.single_episodes * max_steps
    runs = {"JeffB-v1 single (make)": single_env(JEFFB, single_steps),
            "Pendulum-v1 single (make)": single_env("Pendulum-v1", single_steps)}
    for n in VECTOR_SIZES:
        episodes = max(1, min(10, 4096 // (n * 2)))  # about 1.2k-12k batch steps per run
        runs[f"JeffB-v1 vector N={n}"] = jeffb_vector(n, episodes)
    n = VECTOR_SIZES[-1]
    for env_id in VALVE_IDS:
        runs[f"{env_id.split('/')[1]} vector N={n}"] = jeffb_vector(n, 1, env_id)
    train = runs[f"JeffBTrain-v1 vector N={n} autoreset"] = train_vector(n, 1)
    runs.update(bank_runs(n))
    cartpole_action = np.arange(CARTPOLE_ENVS) % 2  # constant pushes: episodes of about ten steps
    runs[f"CartPole-v1 vector N={CARTPOLE_ENVS}"] = vector_env("CartPole-v1", CARTPOLE_ENVS, 1000, cartpole_action)
    runs.update(jax_runs(jax_sizes))
    rates = best_rates(runs, args.repeats)
    single, pendulum = rates["JeffB-v1 single (make)"], rates["Pendulum-v1 single (make)"]
    vector = {str(n): rates[f"JeffB-v1 vector N={n}"] for n in VECTOR_SIZES}
    cartpole = rates[f"CartPole-v1 vector N={CARTPOLE_ENVS}"]
    valves = {env_id: rates[f"{env_id.split('/')[1]} vector N={VECTOR_SIZES[-1]}"] for env_id in VALVE_IDS}
    train_rate = rates[f"JeffBTrain-v1 vector N={n} autoreset"]
    train_steps_only = train.transitions / min(train.step_seconds)
    print("single-env resets:")
    medians = reset_medians(ENV_IDS, args.resets)
    bytes_per_env = runs[f"JeffB-v1 vector N={VECTOR_SIZES[-1]}"].envs.unwrapped.bytes_per_env
    jax_part = jax_figures(runs, rates, train_rate, cartpole, args.repeats) if jax_sizes else {}
    load_after = os.getloadavg()

    figures = {
        "single_env_steps_per_s": single,
        "pendulum_steps_per_s": pendulum,
        "vector_env_steps_per_s": vector,
        "cartpole_vector_4096_steps_per_s": cartpole,
        "valve_vector_4096_steps_per_s": valves,
        "valve_vector_4096_vs_ideal": {env_id: rate / vector["4096"] for env_id, rate in valves.items()},
        "train_vector_4096_autoreset_steps_per_s": train_rate,
        "train_vector_4096_step_only_steps_per_s": train_steps_only,
        **bank_figures(rates, n),
        "reset_median_s": medians,
        **jax_part,
        "bytes_per_env": bytes_per_env,
        "single_vs_pendulum": single / pendulum,
        "vector_4096_vs_cartpole_4096": vector["4096"] / cartpole,
        "load_average_1min": [load_before[0], load_after[0]],
        "cpus": os.cpu_count(),
        "repeats": args.repeats,
    }
    print()
    print(f"single env      {single:14,.0f} steps/s = {single / pendulum:.2f} x Pendulum-v1 ({pendulum:,.0f})")
    for n, rate in vector.items():
        print(f"vector N={n:<5s}  {rate:14,.0f} env-steps/s")
    print(f"vector N=4096   {vector['4096'] / cartpole:14.2f} x CartPole-v1 native vector N=4096 ({cartpole:,.0f})")
    for env_id, rate in valves.items():
        print(f"{env_id.split('/')[1]:<22s} vector N=4096 {rate:14,.0f} env-steps/s = {rate / vector['4096']:.2f} x "
              f"the ideal actuator's")
    size = VECTOR_SIZES[-1]
    print(f"JeffBTrain-v1 vector N={size}: {train_rate:14,.0f} env-steps/s with its autoresets "
          f"({train.transitions // size}-step episodes), {train_steps_only:,.0f} steps alone; CartPole-v1 "
          f"{cartpole:,.0f} with its own (about ten steps an episode)")
    print_bank(figures)
    print(f"single-env reset medians: worst {max(medians.values()) * 1e3:.3f} ms ({max(medians, key=medians.get)})")
    print(f"memory          {bytes_per_env:14,.0f} bytes per env (wave record of a {max_steps}-step episode + state)")
    print(f"load average    {load_before[0]:.2f} -> {load_after[0]:.2f} (1 min) on {os.cpu_count()} CPUs")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=2)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
