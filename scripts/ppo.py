"""PPO (brax) on the Nao's Sprint objective: train, evaluate with the walk course measurement,
write a run folder (argparse; docs/studies.md, "PPO baseline").

    python scripts/ppo.py --run-dir runs/ppo/x --timesteps 5000000
    python scripts/ppo.py --run-dir runs/ppo/cma --cma-budget --wall-budget 420
    python scripts/ppo.py --run-dir runs/ppo/tiny --set num_envs=4 --set batch_size=4 \
        --set num_minibatches=2 --set unroll_length=5 --timesteps 200 --env episode_seconds=1

``--set KEY=VALUE`` sets a field of ``envs.ppo.train.PPOConfig`` (brax's ppo.train
arguments, network sizes, evaluation sizes), ``--env KEY=VALUE`` one of
``envs.ppo.env.SprintEnvConfig``; ``--physics k=v,...`` the model's BuildOptions.
``--cma-budget`` sets the training steps to the CMA-ES layer's simulated world-cycles
(``--layer``, default Walk_Sprint of configs/curriculum/oll2014.yaml); ``--wall-budget S``
stops training after the evaluation past which the next epoch would overrun S seconds.
The run folder gets config.json, curve.json, curve.png, metrics.json (final forward10
course metrics of the policy and of the null action, env steps, wall times) and params.pkl.
"""
import argparse
import contextlib
import dataclasses
import io
import json
import sys
import time


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--run-dir", required=True)
    p.add_argument("--timesteps", type=int, default=None, help="training env steps")
    p.add_argument("--cma-budget", action="store_true",
                   help="training env steps = the CMA-ES layer's world-cycles")
    p.add_argument("--curriculum", default="configs/curriculum/oll2014.yaml")
    p.add_argument("--layer", default="Walk_Sprint")
    p.add_argument("--wall-budget", type=float, default=None, metavar="SECONDS")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a PPOConfig field (repeatable)")
    p.add_argument("--env", action="append", default=[], metavar="KEY=VALUE",
                   help="a SprintEnvConfig field (repeatable)")
    p.add_argument("--physics", default="", help="BuildOptions overrides, k=v,k=v")
    p.add_argument("--reference", action="append", default=[], metavar="NAME=SCORE",
                   help="a forward10 score drawn on the curve (repeatable)")
    p.add_argument("--json", action="store_true", help="print the final metrics as JSON")
    a = p.parse_args(argv)
    with contextlib.redirect_stdout(io.StringIO()):  # "Failed to import warp"
        import jax
    from envs.ppo import train as T
    from envs.ppo.env import NaoSprintEnv, SprintEnvConfig
    from envs.tasks.build import parse_option, parse_physics

    try:
        cfg = T.with_overrides(T.PPOConfig(), a.set, "--set")
        ecfg = T.with_overrides(SprintEnvConfig(), a.env, "--env")
        if a.physics:
            ecfg = dataclasses.replace(ecfg, physics=parse_physics(a.physics))
        budget = T.cma_budget(a.curriculum, a.layer) if a.cma_budget else None
        steps = budget["world_cycles"] if budget else a.timesteps
        if steps is not None:
            cfg = T.with_overrides(cfg, [f"num_timesteps={steps}"])
        if a.wall_budget is not None:
            cfg = T.with_overrides(cfg, [f"wall_budget_s={a.wall_budget}"])
        cfg.check()
        reference = {k: float(v) for k, v in (
            parse_option(kv, "--reference") for kv in a.reference)}
    except ValueError as e:
        raise SystemExit(f"error: {e}") from None

    t0 = time.time()
    env = NaoSprintEnv(ecfg)
    build_s = time.time() - t0
    print(f"device: {jax.devices()[0].device_kind}; env built in {build_s:.1f} s; "
          f"obs {env.observation_size}, actions {env.action_size}; training "
          f"{cfg.planned_env_steps:,} env steps planned"
          + (f", CMA-ES {budget['layer']} budget {budget['world_cycles']:,}" if budget else ""),
          file=sys.stderr)

    def progress(step, row):
        print(f"step {step:>12,}  return {row.get('return', float('nan')):8.3f}  "
              f"progress {row.get('progress', float('nan')):7.3f} m  fell "
              f"{row.get('fell_fraction', float('nan')):.2f}  wall {row['wall_s']:8.1f} s",
              file=sys.stderr, flush=True)

    result = T.train_ppo(env, cfg, progress)
    final = T.evaluate_policy(env, result.make_policy, result.params,
                              cfg.final_eval_scenarios, cfg.final_eval_seed)
    extra = {"device": jax.devices()[0].device_kind, "env_build_s": round(build_s, 3),
             "total_wall_s": round(time.time() - t0, 3), "cma_budget": budget,
             "reference": reference}
    metrics = T.write_run(a.run_dir, env, cfg, result, final, extra)
    pol = final["policy"]
    print(f"final forward10: score {pol['score']:.3f}, forward speed "
          f"{pol['forward_speed']:.3f} m/s, fell {pol['fell_fraction']:.2f}; "
          f"{metrics['total_env_steps']:,} env steps, {metrics['total_wall_s']:.0f} s -> "
          f"{a.run_dir}", file=sys.stderr)
    if a.json:
        print(json.dumps(metrics, indent=1))


if __name__ == "__main__":
    main()
