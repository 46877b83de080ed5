"""brax's PPO on the Nao's Sprint objective (``envs.ppo.env``), evaluated with the walk
course measurement the CMA-ES walk tasks use, and the CMA-ES layer's experience budget.

- :class:`PPOConfig`: typed defaults of ``brax.training.agents.ppo.train.train`` (the
  arguments this baseline sets), checked by :meth:`PPOConfig.check`, plus a wall-clock cap
  (``wall_budget_s``: training stops after the first evaluation past which the next epoch
  would overrun it; brax's loop has no such option, so the stop is an exception raised from
  ``progress_fn`` and the last parameters brax handed to ``policy_params_fn`` are kept).
- :func:`train_ppo` trains and returns a :class:`PPOResult` (the curve of brax's periodic
  evaluations, parameters, env steps, wall time); a ``progress_fn(step, row)`` sees each row.
- :func:`evaluate_policy` scores a policy by the ``forward10`` course of the walk tasks
  (``envs.tasks.course.score_leg``: distance gained toward a target 10 m ahead in 10 s,
  minus 5 for a fall): per scenario one full 10 s episode from the env's start
  distribution, not cut at a fall (the policy acts on, as the CMA-ES walking agent would
  after its getup), so the number means what ``scripts/eval_layer.py --layer Walk_Sprint
  --option course=forward10`` reports for a walk set.
- :func:`cma_budget`: world-cycles a CMA-ES layer simulates (generations x population x
  scenarios x cycles per trial, settle included), read from a curriculum file.
- :func:`write_run`: a run folder (config, curve json + png, final metrics, params).
"""
from __future__ import annotations

import contextlib
import dataclasses
import functools
import json
import math
import os
import time
from collections.abc import Callable

import numpy as np

from envs.ppo.env import CYCLE, SPRINT_TARGET, NaoSprintEnv


@dataclasses.dataclass(frozen=True)
class PPOConfig:
    """Arguments of brax's ``ppo.train`` for this baseline (their brax names), plus the
    network sizes, the wall-clock cap and the final evaluation's size."""

    num_timesteps: int = 50_000_000  # env steps (20 ms cycles) of training
    num_envs: int = 2048
    unroll_length: int = 20
    batch_size: int = 256
    num_minibatches: int = 32
    num_updates_per_batch: int = 4
    discounting: float = 0.97
    learning_rate: float = 3e-4
    entropy_cost: float = 1e-2
    reward_scaling: float = 1.0
    clipping_epsilon: float = 0.2
    gae_lambda: float = 0.95
    max_grad_norm: float | None = 1.0
    normalize_observations: bool = True
    policy_hidden: tuple = (128, 128, 128, 128)
    value_hidden: tuple = (256, 256, 256, 256, 256)
    num_evals: int = 10  # brax's evaluations (the curve's points): with 2 or more, the first
    # runs before training and the others after equal shares of it
    num_eval_envs: int = 128
    deterministic_eval: bool = True
    seed: int = 0
    wall_budget_s: float | None = None  # stop training (after an evaluation) to fit this
    final_eval_scenarios: int = 64  # evaluate_policy's starts for the final policy
    final_eval_seed: int = 20261216

    def check(self) -> PPOConfig:
        """Raise ``ValueError`` naming the first bad field; return self."""
        for name in ("num_timesteps", "num_envs", "unroll_length", "batch_size",
                     "num_minibatches", "num_updates_per_batch", "num_eval_envs",
                     "final_eval_scenarios"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {v!r}")
        if isinstance(self.num_evals, bool) or not isinstance(self.num_evals, int) or \
                self.num_evals < 1:
            raise ValueError(f"num_evals must be an integer >= 1 (1: one evaluation, after "
                             f"training; more: the first before training), got "
                             f"{self.num_evals!r}")
        if (self.batch_size * self.num_minibatches) % self.num_envs:
            raise ValueError(f"batch_size x num_minibatches ({self.batch_size} x "
                             f"{self.num_minibatches}) must be a multiple of num_envs "
                             f"({self.num_envs})")
        for name in ("discounting", "gae_lambda"):
            v = getattr(self, name)
            if not (0.0 < v <= 1.0):
                raise ValueError(f"{name} must be in (0, 1], got {v!r}")
        for name in ("learning_rate", "reward_scaling", "clipping_epsilon"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if not (math.isfinite(self.entropy_cost) and self.entropy_cost >= 0):
            raise ValueError(f"entropy_cost must be >= 0, got {self.entropy_cost!r}")
        if self.wall_budget_s is not None and not self.wall_budget_s > 0:
            raise ValueError(f"wall_budget_s must be > 0 or None, got {self.wall_budget_s!r}")
        for name in ("policy_hidden", "value_hidden"):
            v = tuple(getattr(self, name))
            if not v or any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in v):
                raise ValueError(f"{name} must be a non-empty tuple of layer widths, got {v!r}")
        return self

    # What brax will run (its own arithmetic in ppo.train, repeated here to plan budgets)
    @property
    def steps_per_training_step(self) -> int:
        return self.batch_size * self.unroll_length * self.num_minibatches

    @property
    def epochs(self) -> int:
        """Training epochs (an evaluation follows each)."""
        return max(self.num_evals - 1, 1)

    @property
    def training_steps_per_epoch(self) -> int:
        return math.ceil(self.num_timesteps / (self.epochs * self.steps_per_training_step))

    @property
    def planned_env_steps(self) -> int:
        """Training env steps brax runs for ``num_timesteps`` (a whole number of epochs)."""
        return self.epochs * self.training_steps_per_epoch * self.steps_per_training_step

    def eval_env_steps(self, episode_length: int, n_evals: int | None = None) -> int:
        """Env steps of brax's evaluations (each runs every eval env a whole episode)."""
        return (self.num_evals if n_evals is None else n_evals) * self.num_eval_envs * \
            episode_length

    def brax_kwargs(self) -> dict:
        """Keyword arguments of ``ppo.train`` (everything but env, callbacks, network)."""
        names = ("num_timesteps", "num_envs", "unroll_length", "batch_size", "num_minibatches",
                 "num_updates_per_batch", "discounting", "learning_rate", "entropy_cost",
                 "reward_scaling", "clipping_epsilon", "gae_lambda", "max_grad_norm",
                 "normalize_observations", "num_evals", "num_eval_envs",
                 "deterministic_eval", "seed")
        return {n: getattr(self, n) for n in names}


def network_factory(cfg: PPOConfig):
    from brax.training.agents.ppo import networks as ppo_networks

    return functools.partial(ppo_networks.make_ppo_networks,
                             policy_hidden_layer_sizes=tuple(cfg.policy_hidden),
                             value_hidden_layer_sizes=tuple(cfg.value_hidden))


@dataclasses.dataclass
class PPOResult:
    make_policy: Callable
    params: tuple  # (normalizer, policy, value), brax's
    curve: list  # one dict per brax evaluation
    train_env_steps: int
    eval_env_steps: int
    wall_s: float  # of ppo.train, compile included
    stopped_on_budget: bool
    first_eval_s: float  # wall time to the first evaluation's report (compile, mostly)


@contextlib.contextmanager
def brax_jax_compat():
    """brax 0.14.2 (the newest release, our pin) calls ``jax.device_put_replicated`` in
    ``ppo.train``, which jax removed in 0.10 (our pin: 0.10.2; the GPU image has 0.11.2):
    the call raises ``AttributeError``. While this context is open, ``jax`` has that name
    again, as the drop-in jax's migration guide gives (``jax.device_put`` of the value
    stacked once per device, sharded over the devices on the leading axis); afterwards the
    attribute is removed again. Nothing is patched where jax still has it."""
    import jax

    if "device_put_replicated" in vars(jax):
        yield
        return

    def device_put_replicated(x, devices):
        import jax.numpy as jnp
        from jax.sharding import Mesh, NamedSharding, PartitionSpec

        devices = list(devices)
        sharding = NamedSharding(Mesh(np.array(devices), ("d",)), PartitionSpec("d"))

        def one(v):
            v = jnp.asarray(v)
            return jax.device_put(jnp.broadcast_to(v[None], (len(devices),) + v.shape),
                                  sharding)

        return jax.tree.map(one, x)

    jax.device_put_replicated = device_put_replicated
    try:
        yield
    finally:
        del jax.device_put_replicated


def over_budget(elapsed: float, lap: float, budget: float | None, n_evals_done: int,
                num_evals: int) -> bool:
    """Stop training now? After an evaluation at ``elapsed`` s, when one more epoch and
    evaluation (``lap`` s, the last such interval; 0 before the first) would end past
    ``budget``; never at the last evaluation (training is over then) or without a budget."""
    if budget is None or n_evals_done >= num_evals:
        return False
    return elapsed + lap > budget


class _Budget(Exception):
    """Raised from progress_fn to stop brax's training loop at the wall-clock cap."""


CURVE_KEYS = {  # brax metric -> curve column
    "eval/episode_reward": "return", "eval/episode_reward_std": "return_std",
    "eval/episode_progress": "progress", "eval/episode_fell": "fell_fraction",
    "eval/avg_episode_length": "episode_length", "training/sps": "train_sps",
    "eval/sps": "eval_sps", "eval/epoch_eval_time": "eval_s",
}


def train_ppo(env: NaoSprintEnv, cfg: PPOConfig = PPOConfig(),
              progress_fn: Callable[[int, dict], None] | None = None) -> PPOResult:
    """Train brax's PPO on ``env``; ``progress_fn(env_steps, row)`` after each evaluation
    (row: the curve entry, ``CURVE_KEYS`` columns plus ``step`` and ``wall_s``)."""
    from brax.training.agents.ppo import train as ppo

    cfg.check()
    curve, last = [], {"params": None, "make_policy": None}
    t0 = time.time()
    marks = [t0]

    def on_params(step, make_policy, params):
        last["params"], last["make_policy"] = params, make_policy

    def on_progress(step, metrics):
        now = time.time()
        row = {"step": int(step), "wall_s": round(now - t0, 3)}
        row.update({c: float(metrics[k]) for k, c in CURVE_KEYS.items() if k in metrics})
        curve.append(row)
        if progress_fn is not None:
            progress_fn(int(step), row)
        marks.append(now)
        lap = marks[-1] - marks[-2] if len(marks) > 2 else 0.0
        if over_budget(now - t0, lap, cfg.wall_budget_s, len(curve), cfg.num_evals):
            raise _Budget

    stopped = False
    try:
        with brax_jax_compat():
            make_policy, params, _ = ppo.train(
                environment=env, episode_length=env.episode_length,
                network_factory=network_factory(cfg), progress_fn=on_progress,
                policy_params_fn=on_params, **cfg.brax_kwargs())
    except _Budget:
        stopped = True
        make_policy, params = last["make_policy"], last["params"]
    wall = time.time() - t0
    steps = curve[-1]["step"] if curve else 0
    return PPOResult(make_policy=make_policy, params=params, curve=curve,
                     train_env_steps=int(steps),
                     eval_env_steps=cfg.eval_env_steps(env.episode_length, len(curve)),
                     wall_s=wall, stopped_on_budget=stopped,
                     first_eval_s=curve[0]["wall_s"] if curve else float("nan"))


# ----------------------------------------------------------------------------------------
# the course measurement of the walk tasks


def sprint_course(seconds: float = 10.0):
    """The one-leg course of the Sprint objective: a target ``SPRINT_TARGET`` m straight
    ahead, active ``seconds`` (10 s: the shipped ``forward10``)."""
    from envs.tasks.course import parse_course

    return parse_course({"name": "forward10", "segments": [
        {"kind": "target", "x": SPRINT_TARGET, "y": 0.0, "seconds": seconds}]})


def make_evaluator(env: NaoSprintEnv, make_policy: Callable, n_scenarios: int,
                   deterministic: bool = True):
    """``evaluate(params, key, null) -> dict`` of per-scenario course metrics (arrays of
    ``n_scenarios``): ``params`` brax's policy params; ``null`` True runs the null action
    (zeros) through the same compiled program. One jit: reset, a scan of one episode of
    ``env.step`` (not cut at a fall), ``score_leg`` on the recorded torso path and falls."""
    import jax
    import jax.numpy as jnp

    from envs.nao.obs import fallen
    from envs.tasks import course as C

    course = sprint_course(env.config.episode_seconds)
    arr = {k: jnp.asarray(v[0]) for k, v in course.arrays().items()}
    n = env.episode_length
    if course.cycles != n:
        raise ValueError(f"course of {course.cycles} cycles, episodes of {n}")
    step = jax.vmap(env.step)

    @jax.jit
    def evaluate(params, key, null):
        k_reset, k_act = jax.random.split(key)
        st = jax.vmap(env.reset)(jax.random.split(k_reset, n_scenarios))
        pose = st.pipeline_state.policy_state.start
        pos0 = st.pipeline_state.obs.torso_pos[:, :2]
        policy = make_policy(params, deterministic=deterministic)

        def body(carry, k):
            s = carry
            a, _ = policy(s.obs, k)
            a = jnp.where(null, jnp.zeros_like(a), a)
            s = step(s, a)
            o = s.pipeline_state.obs
            return s, (o.torso_pos[:, :2], fallen(o))

        _, (pos, down) = jax.lax.scan(body, st, jax.random.split(k_act, n))
        pos, down = jnp.swapaxes(pos, 0, 1), jnp.swapaxes(down, 0, 1)  # (S, T, ...)
        fell_now = down & ~jnp.concatenate([jnp.zeros_like(down[:, :1]), down[:, :-1]], 1)

        def score(p0, p, f, ps):
            _, met = C.score_leg(p0, p, f, arr["kind"], C.to_world(arr["xy"], ps),
                                 arr["start"], arr["end"])
            return met

        return jax.vmap(score)(pos0, pos, fell_now, pose)

    return evaluate


def summarize(met: dict) -> dict:
    """Means over scenarios of the course metrics, plus the forward speed (distance gained
    toward the target / the course's seconds) and the fraction of scenarios with a fall."""
    m = {k: np.asarray(v, float) for k, v in met.items()}
    secs = float(m["seconds"][0])
    out = {"scenarios": int(m["score"].shape[0]), "score": float(m["score"].mean()),
           "score_std": float(m["score"].std()),
           "distance_to_target": float(m["distance_to_targets"].mean()),
           "forward_speed": float(m["distance_to_targets"].mean() / secs),
           "fell_fraction": float((m["falls"] > 0).mean()),
           "mean_speed": float(m["mean_speed"].mean()), "seconds": secs}
    return out


def evaluate_policy(env: NaoSprintEnv, make_policy: Callable, params, n_scenarios: int = 64,
                    seed: int = 20261216, with_null: bool = True) -> dict:
    """Course metrics (:func:`summarize`) of the policy and, with ``with_null``, of the null
    action on the same starts; plus the wall time and env steps the evaluation took."""
    import jax

    ev = make_evaluator(env, make_policy, n_scenarios)
    key = jax.random.PRNGKey(seed)
    t = time.time()
    out = {"policy": summarize(jax.device_get(ev(params, key, False)))}
    if with_null:
        out["null_action"] = summarize(jax.device_get(ev(params, key, True)))
    out["wall_s"] = round(time.time() - t, 3)
    out["env_steps"] = n_scenarios * env.episode_length * (2 if with_null else 1)
    return out


# ----------------------------------------------------------------------------------------
# the CMA-ES layer's budget


def cma_budget(curriculum: str = "configs/curriculum/oll2014.yaml",
               layer: str = "Walk_Sprint") -> dict:
    """World-cycles (20 ms) the CMA-ES layer simulates: generations x population x
    scenarios x cycles of one trial (the task's settle plus its course's longest leg, as
    ``envs.tasks.goto`` runs them). Only walk-course layers (their task has ``course``)."""
    import envs.tasks  # noqa: F401  (declares the tasks)
    from envs.tasks import course as C
    from oll import tasks
    from oll.curriculum import Curriculum

    cur = Curriculum.from_yaml(curriculum)
    if layer not in cur.layers:
        raise ValueError(f"{curriculum}: no layer {layer!r}")
    lay = cur.layers[layer]
    opts = tasks.resolved_config(lay.task, **dict(lay.task_options))
    if "course" not in opts:
        raise ValueError(f"layer {layer}: task {lay.task} is not a walk-course task")
    cycles = round(opts["settle"] / CYCLE) + C.load_course(opts["course"]).cycles
    b = lay.budget
    return {"curriculum": curriculum, "layer": layer, "task": lay.task,
            "course": opts["course"], "generations": b.generations,
            "population": b.population, "scenarios": b.scenarios,
            "cycles_per_trial": cycles,
            "world_cycles": b.generations * b.population * b.scenarios * cycles}


# ----------------------------------------------------------------------------------------
# the run folder


def write_run(run_dir: str, env: NaoSprintEnv, cfg: PPOConfig, result: PPOResult,
              final: dict | None, extra: dict | None = None) -> dict:
    """Write ``config.json``, ``curve.json``, ``curve.png``, ``metrics.json`` and
    ``params.pkl`` (brax's (normalizer, policy, value), ``brax.io.model.save_params``) into
    ``run_dir``; return the metrics dict."""
    from brax.io import model as brax_model

    os.makedirs(run_dir, exist_ok=True)
    config = {"env": _jsonable(dataclasses.asdict(env.config)),
              "ppo": _jsonable(dataclasses.asdict(cfg)),
              "episode_length": env.episode_length, "observation_size": env.observation_size,
              "action_size": env.action_size, **(extra or {})}
    _dump(os.path.join(run_dir, "config.json"), config)
    _dump(os.path.join(run_dir, "curve.json"), result.curve)
    final_steps = (final or {}).get("env_steps", 0)
    metrics = {"train_env_steps": result.train_env_steps,
               "eval_env_steps": result.eval_env_steps,
               "final_eval_env_steps": final_steps,
               "total_env_steps": result.train_env_steps + result.eval_env_steps + final_steps,
               "simulated_seconds": (result.train_env_steps + result.eval_env_steps
                                     + final_steps) * CYCLE,
               "train_wall_s": round(result.wall_s, 3),
               "first_eval_wall_s": result.first_eval_s,
               "stopped_on_budget": result.stopped_on_budget,
               "planned_train_env_steps": cfg.planned_env_steps,
               "final": final, **(extra or {})}
    _dump(os.path.join(run_dir, "metrics.json"), metrics)
    if result.params is not None:
        brax_model.save_params(os.path.join(run_dir, "params.pkl"), result.params)
    plot_curve(result.curve, os.path.join(run_dir, "curve.png"),
               (final or {}).get("policy"), (extra or {}).get("reference"))
    return metrics


def plot_curve(curve: list, path: str, final: dict | None = None, reference: dict | None = None):
    """Return (and distance gained) of brax's evaluations against training env steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.6))
    x = [r["step"] for r in curve]
    if curve and "return" in curve[0]:
        y = np.array([r["return"] for r in curve])
        s = np.array([r.get("return_std", 0.0) for r in curve])
        ax.plot(x, y, "o-", label="episode return (eval)")
        ax.fill_between(x, y - s, y + s, alpha=0.2)
    if curve and "progress" in curve[0]:
        ax.plot(x, [r["progress"] for r in curve], "s--", label="distance gained (m)")
    if final is not None:
        ax.axhline(final["score"], color="k", lw=0.8,
                   label=f"final forward10 score {final['score']:.2f}")
    for name, v in (reference or {}).items():
        ax.axhline(v, color="gray", ls=":", lw=0.8)
        ax.annotate(name, (x[-1] if x else 0, v), fontsize=7, ha="right", va="bottom")
    ax.set_xlabel("training env steps (20 ms cycles)")
    ax.set_ylabel("m (fall: -5)")
    ax.set_title("PPO on the Sprint objective (forward10)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _jsonable(v):
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return v


def _dump(path, obj):
    with open(path, "w", encoding="utf-8") as f:
        json.dump(_jsonable(obj), f, indent=1)
        f.write("\n")



def with_overrides(cfg, items, where: str = "--set"):
    """``cfg`` (a frozen config dataclass) with ``key=value`` strings applied, each value
    parsed by the type of the field's current value (int, float, bool, tuple of ints as
    ``128,128``, ``none`` for an optional number; dicts as ``a=1`` pairs are not taken).
    An unknown key or a bad value is a ``ValueError`` naming it."""
    fields = {f.name: f for f in dataclasses.fields(cfg)}
    out = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"{where}: expected KEY=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        k = k.strip()
        if k not in fields:
            raise ValueError(f"{where}: unknown key {k!r}; known: {sorted(fields)}")
        cur = getattr(cfg, k)
        try:
            out[k] = _parse_like(cur, v.strip(), k)
        except ValueError as e:
            raise ValueError(f"{where}: {k}={v!r}: {e}") from None
    return dataclasses.replace(cfg, **out)


_OPTIONAL_NUMBERS = {"max_grad_norm", "wall_budget_s"}


def _parse_like(cur, v: str, name: str):
    if v.lower() == "none" and (cur is None or name in _OPTIONAL_NUMBERS):
        return None
    if isinstance(cur, bool):
        if v.lower() in ("1", "true", "yes"):
            return True
        if v.lower() in ("0", "false", "no"):
            return False
        raise ValueError("expected true or false")
    if isinstance(cur, int):
        return int(v.replace("_", ""))
    if isinstance(cur, float) or cur is None:
        return float(v)
    if isinstance(cur, tuple):
        return tuple(int(x) for x in v.split(",") if x.strip())
    if isinstance(cur, str):
        return v
    raise ValueError(f"field of type {type(cur).__name__} cannot be set from the command line")
