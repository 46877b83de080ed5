"""Curriculum DAG: validation, scheduling, the paradigm classifier, the oll2014 description."""
import json
import subprocess
import sys

import pytest

from oll.curriculum import Curriculum, CurriculumError, draw

OLL2014 = "configs/curriculum/oll2014.yaml"

# The article's labels (Section 5, Appendix A): every layer not listed here is plain SLL.
ARTICLE_LABELS = {
    "KickOff_Kick_Behavior": ["CILB", "PCLL"],
    "GetUp_Front_Behavior": ["PLLR"], "GetUp_Back_Behavior": ["PLLR"],
    "Kick_Fast_Behavior": ["CILB"], "Kick_High_Behavior": ["CILB"],
    "Kick_Low_Behavior": ["CILB"], "Kick_Long_Behavior": ["CILB"],
}
# Parameter counts of Appendix A (skill parameters + position offsets).
ARTICLE_COUNTS = {
    "GetUp_Front_Primitive": 9, "GetUp_Back_Primitive": 26, "KickOff_Touch_Primitive": 15,
    "KickOff_Kick_Primitive": 62, "Kick_Fast_Primitive": 35, "Walk_GoToTarget": 27,
    "KickOff_Kick_Behavior": 7, "Kick_Long_Primitive": 73, "Walk_Sprint": 27,
    "Kick_High_Primitive": 73, "Kick_Low_Primitive": 73, "GetUp_Front_Behavior": 9,
    "GetUp_Back_Behavior": 26, "Walk_PositionToDribble": 27, "Kick_Fast_Behavior": 2,
    "Kick_High_Behavior": 73, "Kick_Low_Behavior": 73, "Kick_Long_Behavior": 73,
}


# Walk layers whose max_step_size_y is not searched: the task ties it to max_step_size_x
# (Appendix A, H2,1: "learned as a single value"; Walk_Sprint is seeded from that set).
TIED_STEP_XY = {"Walk_GoToTarget", "Walk_Sprint"}


def base(**joint):
    return {
        "name": "t", "layer_defaults": {"population": 8},
        "blocks": {"a": {"size": 4}, "b": {"size": 4}, "c": {"size": 2}},
        "layers": [
            {"name": "A", "task": "x", "open": ["a"], "generations": 3},
            {"name": "B", "task": "x", "open": ["b"], "generations": 3},
            {"name": "J", "task": "x", "generations": 2, **joint},
        ],
    }


def labels(**joint):
    return Curriculum.from_dict(base(**joint)).info["J"].paradigms


def test_oll2014_matches_appendix_a():
    out = subprocess.run([sys.executable, "-m", "oll.curriculum", OLL2014, "--json"],
                         capture_output=True, text=True, check=True)
    layers = json.loads(out.stdout)
    assert len(layers) == 19
    assert layers[0]["total_trials"] == 705_000 == sum(d["trials"] for d in layers)
    by = {d["name"]: d for d in layers}
    assert all(d["population"] == 150 for d in layers)
    for name, d in by.items():
        assert d["paradigms"] == ARTICLE_LABELS.get(name, ["SLL"]), name
        if name in ARTICLE_COUNTS:
            assert d["open_count"] == ARTICLE_COUNTS[name] - (name in TIED_STEP_XY), name
    assert by["Walk_ApproachToKick"]["open_count"] > 27  # 27 walk + approach parameters
    assert by["Kick_Long_Primitive"]["seeds_from"] == ["KickOff_Kick_Primitive"]
    assert by["Kick_High_Primitive"]["seeds_from"] == ["Kick_Long_Primitive"]
    assert by["Walk_ApproachToKick"]["seeds_from"] == ["Walk_PositionToDribble"]
    assert by["KickOff_Kick_Behavior"]["reopens_from"] == ["KickOff_Kick_Primitive",
                                                           "KickOff_Touch_Primitive"]
    assert by["GetUp_Front_Behavior"]["reopens_from"] == ["GetUp_Front_Primitive"]
    assert {k: by[k]["generations"] for k in ("KickOff_Touch_Primitive", "Kick_Fast_Behavior",
                                              "GetUp_Back_Primitive")} == \
        {"KickOff_Touch_Primitive": 100, "Kick_Fast_Behavior": 100, "GetUp_Back_Primitive": 200}


def test_oll2014_parallel_layers_and_figure(tmp_path):
    cur = Curriculum.from_yaml(OLL2014)
    assert cur.stages()[0] == ["GetUp_Front_Primitive", "GetUp_Back_Primitive",
                               "KickOff_Touch_Primitive", "KickOff_Kick_Primitive",
                               "Kick_Fast_Primitive"]
    assert cur.parallel("Kick_High_Primitive", "Kick_Low_Primitive")
    assert not cur.parallel("Walk_GoToTarget", "Walk_Sprint")
    path = tmp_path / "fig.png"
    draw(cur, str(path))
    assert path.stat().st_size > 10_000


@pytest.mark.parametrize("path", [OLL2014, "configs/curriculum/synthetic.yaml"])
def test_figure3_is_readable(path):
    """No two texts of the drawing overlap, none sits on a layer box other than its own
    label, no edge runs across a box it does not join, and the legend names every kind of
    edge the curriculum has (the old drawing had 18 overlapping texts on oll2014)."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.legend import Legend
    from matplotlib.path import Path
    from matplotlib.text import Text

    from oll.figure import EDGE_STYLES, edge_list, figure, layout

    cur = Curriculum.from_yaml(path)
    lay = layout(cur)
    fig = figure(cur, lay)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()  # lays the legends out
    renderer = canvas.get_renderer()
    texts = [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    ext = [t.get_window_extent(renderer) for t in texts]
    clash = [(texts[i].get_text(), texts[j].get_text()) for i in range(len(texts))
             for j in range(i) if ext[i].overlaps(ext[j])]
    assert not clash
    assert all(fig.bbox.x0 <= e.x0 and e.x1 <= fig.bbox.x1 and fig.bbox.y0 <= e.y0
               and e.y1 <= fig.bbox.y1 for e in ext)
    ax = fig.axes[0]
    for n, (x0, y0, w, h) in lay.boxes.items():
        box = ax.transData.transform([(x0, y0), (x0 + w, y0 + h)])
        on = [t.get_text() for t, e in zip(texts, ext) if t.get_text() != lay.labels[n]
              and e.x0 < box[1, 0] and box[0, 0] < e.x1 and e.y0 < box[1, 1] and box[0, 1] < e.y1]
        assert not on, (n, on)
    assert {(s, t, k) for s, t, k, _ in edge_list(cur)} == {e[:3] for e in lay.edges}
    for s, t, kind, _, verts, codes in lay.edges:
        pts = np.concatenate([seg(np.linspace(0, 1, 40))
                              for seg, _ in Path(verts, codes).iter_bezier()])
        for n, (x0, y0, w, h) in lay.boxes.items():
            inside = ((pts[:, 0] > x0) & (pts[:, 0] < x0 + w) & (pts[:, 1] > y0)
                      & (pts[:, 1] < y0 + h))
            assert n in (s, t) or not inside.any(), f"{kind} {s} -> {t} crosses {n}"
    legend = {t.get_text() for lg in fig.findobj(Legend) for t in lg.get_texts()}
    kinds = {k for _, _, k, _ in edge_list(cur)}
    assert kinds >= ({"uses", "reopen", "seed"} if path == OLL2014 else {"uses", "reopen"})
    assert {EDGE_STYLES[k][0] for k in kinds} <= legend


@pytest.mark.parametrize("joint, want", [
    ({"open": ["c"], "uses": ["A", "B"]}, ["SLL"]),
    ({"open": ["c"], "reopen": ["a", "b"]}, ["CLL", "CILB"]),
    ({"open": ["c"], "reopen": ["a[0:2]"], "uses": ["B"]}, ["CILB", "PCLL"]),
    ({"open": ["c"], "reopen": ["a[0:2]"]}, ["PCLL"]),
    ({"reopen": ["a[0:2]"], "uses": ["B"]}, ["CILB"]),
    ({"open": ["c"], "reopen": ["a"]}, ["CLL"]),
])
def test_classifier_follows_the_definitions(joint, want):
    assert labels(**joint) == want


def test_pllr_needs_an_intermediate_freeze():
    d = base(open=["c"], uses=["A"])
    d["layers"].append({"name": "R", "task": "x", "generations": 2, "reopen": ["a"],
                        "uses": ["J"]})
    cur = Curriculum.from_dict(d)
    assert cur.info["R"].paradigms == ["PLLR"]
    d["layers"][2]["uses"] = []  # J no longer freezes A: reopening a is not a refinement
    d["layers"][2]["after"] = ["A"]
    assert "PLLR" not in Curriculum.from_dict(d).info["R"].paradigms


@pytest.mark.parametrize("joint, msg", [
    ({"open": ["a"]}, "list it under 'reopen'"),
    ({"reopen": ["c"]}, "was never learned"),
    ({"open": ["c"], "uses": ["Nope"]}, "unknown layer 'Nope'"),
    ({"open": ["zz"]}, "matches no block"),
    ({"open": ["c"], "seeds": [{"from": "q", "to": "c"}]}, "seed block 'q' does not exist"),
    ({"open": ["c"], "seeds": [{"from": "c", "to": "c"}]}, "not learned by any layer"),
    ({"open": ["c"], "colour": "red"}, "unknown field"),
    ({}, "opens no parameters"),
])
def test_invalid_curricula_raise(joint, msg):
    with pytest.raises(CurriculumError, match=msg):
        Curriculum.from_dict(base(**joint))


def test_cycles_are_refused():
    d = base(open=["c"], uses=["A"])
    d["layers"][0]["after"] = ["J"]
    with pytest.raises(CurriculumError, match="cycle"):
        Curriculum.from_dict(d)


def test_variants_change_masks_only():
    v = Curriculum.from_yaml("configs/curriculum/synthetic.yaml", variant="cll")
    assert v.info["Joint"].H.size == 50
    with pytest.raises(CurriculumError, match="no variant"):
        Curriculum.from_yaml("configs/curriculum/synthetic.yaml", variant="nope")


def test_fingerprint_covers_task_and_optimizer_options():
    plain = Curriculum.from_dict(base(open=["c"])).fingerprint()
    assert Curriculum.from_dict(base(open=["c"])).fingerprint() == plain
    physics = Curriculum.from_dict(base(open=["c"], task_options={"physics": {"iterations": 1}}))
    other = Curriculum.from_dict(base(open=["c"], task_options={"physics": {"iterations": 2}}))
    opt = Curriculum.from_dict(base(open=["c"], optimizer={"strategy": "SNES"}))
    assert len({plain, physics.fingerprint(), other.fingerprint(), opt.fingerprint()}) == 4
