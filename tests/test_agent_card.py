"""scripts/evaluate_agent.py: the agent card (every behaviour in MuJoCo C), quick mode on
the hand-written agent, and its one-line errors."""
import json
import os
import subprocess
import sys
import types

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(ROOT, "scripts", "evaluate_agent.py")


def _run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=900)


@pytest.mark.slow  # ~170 s on 2 cores (every behaviour replayed in C)
def test_quick_card_of_the_hand_written_agent(tmp_path):
    r = _run("--defaults", "--quick", "--json", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr[-2000:]
    card = json.loads(r.stdout.strip().splitlines()[-1])
    assert card == json.loads((tmp_path / "agent_card.json").read_text())
    fwd = card["walk"]["goto"]["forward"]
    assert 0.2 < fwd["speed"] < 0.6 and fwd["falls"] == 0  # the hand-tuned set: 0.37 m/s
    assert card["getup"]["getup_front"]["pushed"]["standing_at_end"]
    assert card["kick"]["kick_fast"]["kicked"] and card["kick"]["kick_fast"]["dist_forward"] > 0.5
    md = (tmp_path / "agent_card.md").read_text()
    assert "| goto |" in md and "Kick_Fast after a walk approach" in md


def test_bad_invocations_fail_in_one_line(tmp_path):
    r = _run()
    assert r.returncode != 0 and "one of them" in r.stderr
    r = _run(str(tmp_path / "nowhere"))
    assert r.returncode != 0 and "no such run folder" in r.stderr
    (tmp_path / "run" / "params").mkdir(parents=True)
    r = _run(str(tmp_path / "run"))
    assert r.returncode != 0 and "no learned parameter file" in r.stderr
    bad = tmp_path / "bad.txt"
    bad.write_text("walk_goto.phase_length nan\n")
    r = _run("--params", str(bad))
    assert r.returncode != 0 and "bad.txt" in r.stderr.strip().splitlines()[-1]
    r = _run("--defaults", "--step-y-ratio", "0")
    assert r.returncode != 0 and "step_y_ratio must be a number in (0, 2]" in r.stderr


def test_a_finished_run_of_the_robots_tasks_gets_its_card(tmp_path, monkeypatch):
    """oll.tasks.write_cards (what run_curriculum calls once a whole curriculum is done)
    reaches envs.agent_card for the Nao's tasks only, with the run's params/all.txt; a card
    of the same mode is kept unless told to overwrite it (the replays are stubbed here)."""
    from envs import agent_card as AC
    from oll.curriculum import Curriculum
    from oll.tasks import provided_blocks, write_cards

    calls = []

    def fake_card(files, body_type, quick, step_y_ratio=1.0, curriculum=None):
        calls.append((files, body_type, quick) + ((step_y_ratio,) if step_y_ratio != 1 else ()))
        curricula.append(curriculum)
        return {"params": files, "quick": quick}

    curricula = []

    monkeypatch.setattr(AC, "agent_card", fake_card)
    monkeypatch.setattr(AC, "card_markdown", lambda card: "# card\n")
    synthetic = Curriculum.from_yaml(os.path.join(ROOT, "configs/curriculum/synthetic.yaml"))
    assert write_cards(synthetic, str(tmp_path), "quick") == [] and calls == []
    spec = {"name": "kicks", "layer_defaults": {"population": 4, "scenarios": 1},
            "blocks": {"kick_fast": {"size": 33}},
            "layers": [{"name": "K", "id": "L1", "task": "kick_fast_primitive",
                        "open": ["kick_fast"], "generations": 1,
                        "task_options": {"body_type": 2}}]}
    robot = Curriculum.from_dict(spec, blocks=provided_blocks(["kick_fast"], body_type=2))
    (tmp_path / "params").mkdir()
    (tmp_path / "params" / "all.txt").write_text("")
    written = write_cards(robot, str(tmp_path), "quick")
    assert written == [str(tmp_path / n) for n in ("agent_card.json", "agent_card.md")]
    assert calls == [([str(tmp_path / "params" / "all.txt")], 2, True)]
    assert json.loads((tmp_path / "agent_card.json").read_text())["quick"] is True
    assert write_cards(robot, str(tmp_path), "quick", overwrite=False) == []
    assert len(write_cards(robot, str(tmp_path), "full", overwrite=False)) == 2
    assert calls[-1][2] is False
    # the walk layers' step_y_ratio reaches the card's walk measurements; two differ: refused
    walk = {"name": "walk", "layer_defaults": {"population": 4, "scenarios": 1},
            "blocks": {"walk_goto": {"size": 27}, "walk_sprint": {"size": 27}},
            "layers": [{"name": n, "id": f"L{i}", "task": "walk_goto_target",
                        "open": [b], "generations": 1,
                        "task_options": {"step_y_ratio": 0.77}}
                       for i, (n, b) in enumerate((("W", "walk_goto"), ("V", "walk_sprint")))]}
    blocks = provided_blocks(["walk_goto", "walk_sprint"], body_type=0)
    walk_cur = Curriculum.from_dict(walk, blocks=blocks)
    write_cards(walk_cur, str(tmp_path), "quick")
    assert calls[-1][1:] == (0, True, 0.77)
    assert curricula[-1] is walk_cur  # the course layers are built from the run's own
    walk["layers"][1]["task_options"]["step_y_ratio"] = 1.0
    with pytest.raises(ValueError, match="step_y_ratio"):
        write_cards(Curriculum.from_dict(walk, blocks=blocks), str(tmp_path), "quick")


def test_the_course_section_builds_the_runs_own_layers(monkeypatch):
    """A run's curriculum that has a course layer is the one it is measured with (its task
    options count); a layer the run lacks comes from the 2014 curriculum."""
    from envs import agent_card as AC
    from envs.tasks import course_cli

    seen = []

    def fake_course(course, layer, files, body_type, curriculum, task_options):
        seen.append((layer, curriculum))
        return {"course": course, "score": 1.0, "falls": 0, "targets_reached": 1,
                "targets": 1, "mean_speed": 0.5}

    monkeypatch.setattr(course_cli, "evaluate_course", fake_course)

    run = types.SimpleNamespace(layers={"Walk_GoToTarget": None})
    out = AC.course_section(None, 0, False, 1.0, run)
    assert set(out) == {"Walk_GoToTarget", "Walk_Sprint"}
    assert seen == [("Walk_GoToTarget", run), ("Walk_Sprint", AC.CURRICULUM)]


def _run_folder(tmp_path, overrides):
    """A run folder as scripts/train.py leaves it: its resolved config and a params file."""
    from omegaconf import OmegaConf
    from test_bad_input import compose

    run = tmp_path / "run"
    (run / "params").mkdir(parents=True)
    (run / "params" / "all.txt").write_text("")
    cfg = compose(["curriculum=oll2014", *overrides], run)
    (run / "config_resolved.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    return run


def test_a_run_folder_is_carded_as_the_run_built_it(tmp_path, monkeypatch):
    """scripts/evaluate_agent.py RUN_DIR rebuilds the run's curriculum from its
    config_resolved.yaml: the card gets the run's body type, walk step_y_ratio and layers
    (their task options); --body-type still overrides; a malformed config is one line."""
    from test_bad_input import _load_script

    from envs import agent_card as AC

    seen = []

    def fake_card(files, body_type, quick, approach_scenarios, step_y_ratio, curriculum):
        seen.append((body_type, step_y_ratio, curriculum))
        return {"params": files}

    monkeypatch.setattr(AC, "agent_card", fake_card)
    monkeypatch.setattr(AC, "card_markdown", lambda card: "# card\n")
    script = _load_script("evaluate_agent")
    run = _run_folder(tmp_path, ["+task_options.body_type=2",
                                 "+task_options.step_y_ratio=0.77"])
    assert script.main([str(run), "--quick"]) == 0
    body_type, ratio, cur = seen[-1]
    assert (body_type, ratio) == (2, 0.77)
    assert cur.layers["Walk_GoToTarget"].task_options["body_type"] == 2
    assert cur.layers["Kick_Fast_Behavior"].task_options["step_y_ratio"] == 0.77
    assert script.main([str(run), "--quick", "--body-type", "1"]) == 0
    assert seen[-1][:2] == (1, 0.77)
    # a folder without the config (params only): the 2014 curriculum, type 0, ratio 1
    (run / "config_resolved.yaml").rename(run / "elsewhere.yaml")
    assert script.main([str(run), "--quick"]) == 0
    assert seen[-1] == (0, 1.0, AC.CURRICULUM)
    (run / "config_resolved.yaml").write_text("curriculum: [unclosed\n")
    with pytest.raises(SystemExit) as e:
        script.main([str(run), "--quick"])
    assert "config_resolved.yaml" in str(e.value) and "\n" not in str(e.value)
    from oll.config import ConfigError, run_config
    from oll.tasks import set_task_packages

    set_task_packages(None)
    (run / "config_resolved.yaml").write_text("seed: 0\n")
    with pytest.raises(ConfigError, match="no curriculum, budget, task_options, variant"):
        run_config(str(run))
    with pytest.raises(ConfigError, match="not found"):
        run_config(str(tmp_path))


def test_the_kick_approach_is_built_from_the_runs_curriculum(monkeypatch):
    """The card's Kick_Fast_Behavior after a walk approach uses the run's own layer where
    the run has it, else the 2014 curriculum's."""
    from envs import agent_card as AC
    from envs.skills import cli as skills_cli
    from envs.tasks import agent_cli

    seen = []

    def fake_agent(layer, files, body_type, scenarios, curriculum):
        seen.append(curriculum)
        return {"mean": dict.fromkeys(("fitness", "kick_started", "kicked", "ran_into_ball",
                                       "fell", "dist_forward", "approach_time"), 0.0),
                "scenarios": [{}]}

    monkeypatch.setattr(agent_cli, "evaluate_agent_task", fake_agent)
    monkeypatch.setattr(skills_cli, "evaluate", lambda *a, **k: (
        {"kicked": True, "dist_forward": 1.0, "kick_time": 1.0, "fitness": 1.0}, None, None))
    run = types.SimpleNamespace(layers={"Kick_Fast_Behavior": None})
    AC.kick_section(None, 0, True, 1, run)
    AC.kick_section(None, 0, True, 1, types.SimpleNamespace(layers={}))
    assert seen == [run, AC.CURRICULUM]
