"""scripts/bench_layer.py (and the layer builder it shares with eval_layer.py): bad input is
refused at once; (slow) a real layer is timed on CPU."""
import json

import pytest

from scripts import bench_layer


def test_unknown_layer_is_a_clear_error():
    with pytest.raises(SystemExit, match="unknown layer 'GetUp_Sideways'"):
        bench_layer.main(["--layer", "GetUp_Sideways"])


def test_epochs_must_be_positive():
    with pytest.raises(SystemExit, match="--every and --epochs"):
        bench_layer.main(["--layer", "GetUp_Front_Primitive", "--epochs", "0"])


@pytest.mark.slow
def test_times_one_real_layer(capsys):
    assert bench_layer.main(["--layer", "GetUp_Front_Primitive", "--population", "4",
                             "--scenarios", "1", "--every", "1", "--epochs", "1",
                             "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["worlds"] == 4 and out["generations"] == 200
    assert out["compile_s"] > 0 and out["s_per_generation"] > 0
    assert out["cycles_per_trial"] == 250  # the fall (up to 1 s) + 4 s window, 20 ms cycles
    steps = 4 * out["cycles_per_trial"] * 4  # worlds x cycles x 5 ms physics steps per cycle
    assert out["physics_steps_per_s"] == pytest.approx(steps / out["s_per_generation"], rel=1e-2)
    assert -4.0 <= out["last_mean_fitness"] <= 0.0


def test_eval_layer_refuses_an_unknown_layer():
    from scripts import eval_layer

    with pytest.raises(SystemExit, match="unknown layer 'Kick_Sideways'"):
        eval_layer.main(["--layer", "Kick_Sideways"])
