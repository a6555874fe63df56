"""The callbacks of a training (stable-baselines3's ``BaseCallback``): its budget of wall time, the evaluation on
held-out seeds, the checkpoints, the critic's warm-up, the progress lines and the stop on a signal."""


import contextlib
import math
import signal
import sys
import threading
import time
import zipfile
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.policies import ActorCriticPolicy

import aalc_gym  # noqa: F401  (registers the env ids)

from ..common.files import (
    atomic_path,
    replace_folder,
    temporary_folder,
    write_text,
)
from ..common.progress import ProgressLog
from ..runs import run_folder
from ..runs.run_folder import CONFIG_FILE


class WallClock:
    """The seconds of training of a run: ``before`` (those of the sessions it continues), then this session's since
    :meth:`start`."""

    def __init__(self, before: float = 0.0):
        self.before = before
        self.started: float | None = None

    def start(self) -> None:
        self.started = time.perf_counter()

    def seconds(self) -> float:
        return self.before + (0.0 if self.started is None else time.perf_counter() - self.started)


class TimeBudget(BaseCallback):
    """Stops training at the first env step once ``clock`` reads ``seconds`` or more: an update under way (PPO's
    epochs over a rollout, an off-policy algorithm's gradient steps) finishes first."""

    def __init__(self, seconds: float, clock: WallClock):
        super().__init__()
        self.seconds, self.clock, self.spent = seconds, clock, False

    def _on_step(self) -> bool:
        self.spent = self.clock.seconds() >= self.seconds
        return not self.spent

    def seconds_left(self) -> float:
        """Seconds of the budget not yet spent."""
        return self.seconds - self.clock.seconds()


class HeldOutEvalCallback(EvalCallback):
    """EvalCallback that replays the same held-out seeds at every evaluation, so the curve compares like
    with like, records the seconds of training at each (``train_seconds`` in ``evaluations.npz``, by ``clock``)
    and continues the evaluations of a resumed run."""

    def __init__(self, eval_env, eval_seed: int, clock: WallClock, **kwargs):
        super().__init__(eval_env, **kwargs)
        self.eval_seed, self.clock = eval_seed, clock
        self.evaluations_seconds: list[float] = []

    def continue_from(self, path: Path, steps: int) -> None:
        """Start from the evaluations in ``path`` (an ``evaluations.npz``) up to ``steps`` (those of the run
        that continues); with a note, afresh if it cannot be read."""
        try:
            data = run_folder.read_evaluations(path)
            timesteps, results, lengths = (data[k].tolist() for k in ("timesteps", "results", "ep_lengths"))
            seconds = data["train_seconds"].tolist() if "train_seconds" in data else [math.nan] * len(timesteps)
            kept = [i for i, t in enumerate(timesteps) if t <= steps]
            self.evaluations_timesteps = [timesteps[i] for i in kept]
            self.evaluations_results = [results[i] for i in kept]
            self.evaluations_length = [lengths[i] for i in kept]
            self.evaluations_seconds = [seconds[i] for i in kept]
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as err:
            print(f"--resume: {path} cannot be read ({type(err).__name__}): the learning curve restarts at "
                  f"{steps} steps", file=sys.stderr)

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            self.eval_env.seed(self.eval_seed)
            self.evaluations_seconds.append(round(self.clock.seconds(), 3))
            if self.log_path is not None:  # EvalCallback's np.savez, made atomic, with the seconds
                with atomic_path(self.log_path + ".npz") as tmp:
                    self.log_path, final = str(tmp), self.log_path
                    try:
                        going_on = super()._on_step()
                    finally:
                        self.log_path = final
                    np.savez(tmp, timesteps=self.evaluations_timesteps, results=self.evaluations_results,
                             ep_lengths=self.evaluations_length, train_seconds=self.evaluations_seconds)
                return going_on
        return super()._on_step()


class Checkpoints(BaseCallback):
    """Every ``freq`` calls, the run so far as a run folder ``checkpoints/<steps>`` with the run's
    ``config.yaml`` text ``config``, ``status`` fields and the seconds of training by ``clock`` (each opens like a
    run, in an env of its layout)."""

    def __init__(self, freq: int, folder: Path, total_timesteps: int, config: str, status: dict, clock: WallClock):
        super().__init__()
        self.freq, self.folder, self.total_timesteps = freq, folder, total_timesteps
        self.config, self.status, self.clock = config, status, clock

    def _on_step(self) -> bool:
        if self.n_calls % self.freq == 0:
            self.folder.mkdir(exist_ok=True)
            checkpoint = self.folder / f"{self.num_timesteps:09d}"
            with temporary_folder(checkpoint) as tmp:  # renamed once written: a checkpoint is whole or absent
                write_text(tmp / CONFIG_FILE, self.config)
                run_folder.save_run(tmp, self.model, self.model.get_vec_normalize_env(), "checkpoint",
                                    total_timesteps=self.total_timesteps, train_seconds=self.clock.seconds(),
                                    **self.status)
                replace_folder(tmp, checkpoint)
        return True


class CriticWarmup(BaseCallback):
    """Freezes the actor (its network, action layer and log std) for the rollouts that start before ``steps``
    transitions: only the critic learns from them."""

    def __init__(self, steps: int):
        super().__init__()
        self.steps = steps

    def _on_rollout_start(self) -> None:
        policy = self.model.policy
        if not isinstance(policy, ActorCriticPolicy):
            raise TypeError(f"the critic warmup needs an actor-critic policy, got {type(policy).__name__}")
        frozen = self.model.num_timesteps < self.steps
        for p in [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters(), policy.log_std]:
            p.requires_grad_(not frozen)

    def _on_step(self) -> bool:
        return True



class ProgressLines(BaseCallback):
    """Progress lines of the training (:class:`~agents.common.progress.ProgressLog`) up to ``total_timesteps`` or the
    end
    of ``budget``, each with the mean cost per step of the latest evaluation of ``evaluation`` on the held-out
    episodes, if any."""

    def __init__(self, total_timesteps: int, evaluation: EvalCallback, budget: TimeBudget | None = None):
        super().__init__()
        self.total_timesteps, self.evaluation, self.budget = total_timesteps, evaluation, budget
        self.log: ProgressLog | None = None
        self.held_out, self.evaluations = "", 0  # the note, and the evaluations it reports

    def _on_training_start(self) -> None:
        left = None if self.budget is None else self.budget.seconds_left
        self.log = ProgressLog("train", self.total_timesteps, "steps", start=self.num_timesteps, seconds_left=left)

    def _on_step(self) -> bool:
        assert self.log is not None
        results = self.evaluation.evaluations_results
        if len(results) != self.evaluations:
            rewards, steps = np.asarray(results[-1], float), np.asarray(self.evaluation.evaluations_length[-1], float)
            self.held_out = (f"held-out cost {float(np.mean(-rewards / steps)):.3f}/step "
                             f"(at {int(self.evaluation.evaluations_timesteps[-1]):,} steps)")
            self.evaluations = len(results)
        self.log.update(self.num_timesteps, self.held_out)
        return True


class StopOnSignal(BaseCallback):
    """Stops training at the next step after SIGINT or SIGTERM (a second signal interrupts at once)."""

    def __init__(self):
        super().__init__()
        self.signal: int | None = None

    def _on_step(self) -> bool:
        return self.signal is None

    @contextlib.contextmanager
    def installed(self):
        def handler(signum, frame):
            if self.signal is not None:
                raise KeyboardInterrupt
            self.signal = signum
            print(f"\n{signal.Signals(signum).name}: saving the run at the next step (again to stop now)",
                  flush=True)

        if threading.current_thread() is not threading.main_thread():  # e.g. a Ray Tune trial: no handlers
            yield self
            return
        previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for s, h in previous.items():
                signal.signal(s, h)
