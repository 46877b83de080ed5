"""The kick tasks' ``fall_fails`` option: a fall fails the trial, in the MJX task's scoring
and in the MuJoCo C replay alike (one ``envs.tasks.kick.trial_fitness``)."""
import os

import jax.numpy as jnp
import pytest

from envs.skills import cli
from envs.tasks import kick
from oll import tasks

LEARNED_LONG = os.path.join(os.path.dirname(__file__), "..", "results",
                            "kick_long_rerun_300x150x2", "kick_long.learned.params")


def _measurements(fell):
    return {"kicked": jnp.array([True, True]), "fell": jnp.array(fell),
            "dist_forward": jnp.array([4.0, 6.0]), "kick_time": jnp.array([0.5, 0.5])}


def test_fall_fails_turns_a_fallen_trial_into_the_failure_value():
    m = _measurements([False, True])
    plain = tasks.configure("kick_long_primitive")
    strict = tasks.configure("kick_long_primitive", fall_fails=True)
    assert plain.fall_fails is False  # Appendix A's long kick ignores falls
    assert list(kick.trial_fitness(plain, kick.long_fitness, m)) == [4.0, 6.0]
    assert list(kick.trial_fitness(strict, kick.long_fitness, m)) == [4.0, kick.FAILURE]
    assert set(kick.FITNESS) == {n for n in tasks.declarations() if n.endswith("_primitive")
                                 and n.startswith(("kick", "kickoff"))}
    with pytest.raises(tasks.TaskOptionError, match="'fall_fails' must be bool"):
        tasks.resolved_config("kick_long_primitive", fall_fails="yes")


def test_the_c_replay_scores_the_learned_long_kick_with_and_without_the_option():
    """The 2026-12-23 Kick_Long rerun kicks 9.86 m in MuJoCo C and falls."""
    met, _, _ = cli.evaluate("kick_long", param_files=[LEARNED_LONG])
    assert met["kicked"] and met["fell"] and met["fitness"] > 9.0
    strict, _, _ = cli.evaluate("kick_long", param_files=[LEARNED_LONG], fall_fails=True)
    assert strict["fitness"] == kick.FAILURE
    assert strict["dist_forward"] == met["dist_forward"]
