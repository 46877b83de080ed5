"""The article's Figure 3 for any curriculum: layers in rows by stage, arrows for dependencies.

Each stage (``Curriculum.stages()``) is a row of boxes, labelled with the layer's name and the
number of parameters it searches, coloured by paradigm. Arrows follow the article: solid for
frozen values a task ``uses`` (drawn thin and grey, one bundle per source layer, so the many of
them stay behind), dashed red for ``reopen`` (parameters relearned) and dotted blue for
``seeds`` (values that start new parameters), both bold with their parameter counts;
``after`` (pure ordering) is dash-dotted grey. Edges that skip stages run through the gaps
between the boxes of the stages they cross (a layered, Sugiyama-style drawing: rows ordered
to cut crossings, then positions pulled toward neighbours), never across a box.

``layout(curriculum)`` is the pure geometry (inches); ``figure`` renders it, ``draw`` saves it.
"""
from __future__ import annotations

import dataclasses
import itertools

PARADIGM_COLOURS = {"CILB": "#f4a261", "PCLL": "#8fd694", "PLLR": "#f6e27f", "CLL": "#9ecae1",
                    "SLL": "#e0e0e0"}
# kind -> (legend text, colour, line style, line width, z-order); drawn in this order
EDGE_STYLES = {
    "uses": ("uses: frozen learned values (the source's count is in its box)", "#8c8c8c", "-",
             0.7, 1),
    "after": ("after: ordering only", "#8c8c8c", "-.", 0.9, 2),
    "seed": ("seed: values seeding new parameters", "#1f5fbf", ":", 1.8, 3),
    "reopen": ("reopen: parameters relearned (overlap)", "#d62728", "--", 1.6, 4),
}
FONT = 7  # points
PAD, BOX_H, ROW_GAP, GAP, DUMMY_GAP = 0.08, 0.42, 0.75, 0.22, 0.12  # inches
MARGIN, STAGE_LABEL_W, MIN_W, LEGEND_W = 0.15, 0.55, 1.1, 5.2


@dataclasses.dataclass
class Layout:
    """Geometry of the drawing in inches (y grows upwards, stage 0 on top)."""

    boxes: dict  # layer -> (x0, y0, w, h)
    labels: dict  # layer -> box text
    edges: list  # (src, dst, kind, count, verts, codes): a Bezier path from src to dst
    edge_labels: list  # (text, x, y, kind)
    stage_labels: list  # (text, x, y)
    width: float
    height: float


def edge_list(curriculum) -> list:
    """(source, target, kind, count) for every dependency; several seeds of one pair merge."""
    reg, out = curriculum.registry, []
    for n in curriculum.order:
        info = curriculum.info[n]
        out += [(u, n, "uses", int(curriculum.info[u].H.size)) for u in info.layer.uses]
        out += [(s, n, "reopen", len(idx)) for s, idx in sorted(info.reopens_from.items())]
        seeds = {}
        for s, seed in info.seeds_from:
            seeds[s] = seeds.get(s, 0) + reg.blocks[seed.src].size
        out += [(s, n, "seed", c) for s, c in seeds.items()]
        linked = {e[0] for e in out if e[1] == n}
        out += [(a, n, "after", None) for a in info.layer.after if a not in linked]
    return out


def _text_size(text: str) -> tuple[float, float]:
    """Width and height (inches) of ``text`` at FONT points, measured by the Agg renderer."""
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.font_manager import FontProperties

    r, prop = RendererAgg(10, 10, 72), FontProperties(size=FONT)
    lines = text.split("\n")
    w = max(r.get_text_width_height_descent(s, prop, ismath=False)[0] for s in lines)
    return w / 72, 1.25 * FONT * len(lines) / 72


def _project(desired, seps):
    """Closest positions to ``desired`` (least squares) keeping x[i+1] - x[i] >= seps[i]."""
    c = [0.0]
    for s in seps:
        c.append(c[-1] + s)
    blocks = []  # pool adjacent violators on y = x - c
    for t in (d - ci for d, ci in zip(desired, c)):
        blocks.append([t, 1])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            v, n = blocks.pop()
            blocks[-1] = [(blocks[-1][0] * blocks[-1][1] + v * n) / (blocks[-1][1] + n),
                          blocks[-1][1] + n]
    y = [v for v, n in blocks for _ in range(n)]
    return [yi + ci for yi, ci in zip(y, c)]


def layout(curriculum) -> Layout:
    """Place the stages in rows and route every edge of ``edge_list`` between the boxes."""
    edges = edge_list(curriculum)
    level = {n: curriculum.info[n].level for n in curriculum.order}
    labels = {n: f"{n}\n({curriculum.info[n].H.size})" for n in curriculum.order}
    width = {n: max(MIN_W, _text_size(t)[0] + 2 * PAD) for n, t in labels.items()}
    # Chains of dummy nodes carry edges across the stages they skip: one chain per source
    # for its 'uses' (a bundle), one per edge of any other kind.
    chains, hops = {}, []  # chain key -> {level: dummy}; hops: (edge index, node list)
    for i, (s, t, kind, _) in enumerate(edges):
        key = ("uses", s) if kind == "uses" else (kind, s, t)
        ch = chains.setdefault(key, {})
        for lv in range(level[s] + 1, level[t]):
            ch.setdefault(lv, ("~",) + key + (lv,))
            level[ch[lv]], width[ch[lv]] = lv, 0.0
        hops.append((i, [s] + [ch[lv] for lv in range(level[s] + 1, level[t])] + [t]))
    up, down = {n: set() for n in level}, {n: set() for n in level}
    for _, nodes in hops:
        for a, b in itertools.pairwise(nodes):
            down[a].add(b)
            up[b].add(a)
    rows = [[] for _ in range(max(level.values()) + 1)]
    for n in curriculum.order:
        rows[level[n]].append(n)
    for _, nodes in hops:  # dummies start next to where their chain comes from
        for n in nodes[1:-1]:
            if n not in rows[level[n]]:
                rows[level[n]].append(n)

    def crossings(rs):
        pos = {n: k for r in rs for k, n in enumerate(r)}
        total = 0
        for r in rs[:-1]:
            es = [(pos[a], pos[b]) for a in r for b in down[a]]
            total += sum((a1 - a2) * (b1 - b2) < 0 for k, (a1, b1) in enumerate(es)
                         for a2, b2 in es[k + 1:])
        return total

    best = ([list(r) for r in rows], crossings(rows))
    for sweep in range(12):  # barycentre ordering, alternating down and up
        pos = {n: k for r in rows for k, n in enumerate(r)}
        order = range(1, len(rows)) if sweep % 2 == 0 else range(len(rows) - 2, -1, -1)
        for lv in order:
            nb = up if sweep % 2 == 0 else down
            bary = {n: (sum(pos[m] for m in nb[n]) / len(nb[n]) if nb[n] else pos[n])
                    for n in rows[lv]}
            rows[lv].sort(key=lambda n: bary[n])
            pos.update({n: k for k, n in enumerate(rows[lv])})
        c = crossings(rows)
        if c < best[1]:
            best = ([list(r) for r in rows], c)
    rows = best[0]

    def seps(r):
        return [(width[a] + width[b]) / 2 + (GAP if isinstance(a, str) and isinstance(b, str)
                                             else DUMMY_GAP) for a, b in itertools.pairwise(r)]

    x = {}
    for r in rows:
        x.update(zip(r, _project([0.0] * len(r), seps(r))))
    for it in range(40):  # pull every node toward the mean of its neighbours
        for r in (rows if it % 2 == 0 else rows[::-1]):
            want = [sum(x[m] for m in up[n] | down[n]) / len(up[n] | down[n])
                    if up[n] | down[n] else x[n] for n in r]
            x.update(zip(r, _project(want, seps(r))))
    lo, hi = min(x[n] - width[n] / 2 for n in x), max(x[n] + width[n] / 2 for n in x)
    # room on the left for the stage labels; a narrow drawing is centred over the legend
    x0 = lo - STAGE_LABEL_W - MARGIN - max(0.0, (LEGEND_W - (hi - lo)) / 2 - STAGE_LABEL_W)
    x = {n: v - x0 for n, v in x.items()}
    pitch = BOX_H + ROW_GAP
    top = {lv: MARGIN + 0.1 + (len(rows) - lv) * pitch - ROW_GAP for lv in range(len(rows))}
    boxes = {n: (x[n] - width[n] / 2, top[level[n]] - BOX_H, width[n], BOX_H)
             for n in curriculum.order}

    # Anchors: a node's outgoing hops share a point per next node (and kind), spread along
    # its bottom edge in the order of where they go; incoming ones likewise on its top edge.
    out_keys, in_keys = {n: set() for n in level}, {n: set() for n in level}
    for i, nodes in hops:
        kind = edges[i][2]
        for a, b in itertools.pairwise(nodes):
            out_keys[a].add((x[b], kind, b))
            in_keys[b].add((x[a], kind, a))

    def anchor(n, key, keys):
        if not isinstance(n, str):
            return x[n]
        ks = sorted(keys[n], key=lambda k: (k[0], list(EDGE_STYLES).index(k[1])))
        f = (ks.index(key) + 1) / (len(ks) + 1)
        return x[n] - 0.4 * width[n] + 0.8 * width[n] * f

    routed = []
    for i, nodes in hops:
        s, t, kind, count = edges[i]
        verts, codes = [], []
        for a, b in itertools.pairwise(nodes):
            xa = anchor(a, (x[b], kind, b), out_keys)
            xb = anchor(b, (x[a], kind, a), in_keys)
            ya, yb = top[level[a]] - BOX_H, top[level[b]]
            if not verts:
                verts, codes = [(xa, ya)], [1]
            elif verts[-1] != (xa, ya):  # through a dummy: straight down its row
                verts.append((xa, ya))
                codes.append(2)
            k = (ya - yb) / 2
            verts += [(xa, ya - k), (xb, yb + k), (xb, yb)]
            codes += [4, 4, 4]
        routed.append((s, t, kind, count, verts, codes))

    # Counts of the bold edges, on their last hop, at the first spot free of other text.
    taken = [(bx, by, bx + bw, by + bh) for bx, by, bw, bh in boxes.values()]
    edge_labels = []
    for s, t, kind, count, verts, _ in routed:
        if kind not in ("reopen", "seed"):
            continue
        p0, c0, c1, p1 = verts[-4:]
        w, h = _text_size(str(count))
        w, h = w + 0.06, h + 0.02
        for f in (0.5, 0.35, 0.65, 0.22, 0.78, 0.42, 0.58, 0.28, 0.72):
            g = 1 - f
            px = g**3 * p0[0] + 3 * g * g * f * c0[0] + 3 * g * f * f * c1[0] + f**3 * p1[0]
            py = g**3 * p0[1] + 3 * g * g * f * c0[1] + 3 * g * f * f * c1[1] + f**3 * p1[1]
            bb = (px - w / 2, py - h / 2, px + w / 2, py + h / 2)
            if not any(bb[0] < o[2] and o[0] < bb[2] and bb[1] < o[3] and o[1] < bb[3]
                       for o in taken):
                break
        taken.append(bb)
        edge_labels.append((str(count), px, py, kind))
    stage_labels = [(f"stage {lv + 1}", MARGIN, top[lv] - BOX_H / 2) for lv in range(len(rows))]
    right = max(bx + bw for bx, _, bw, _ in boxes.values()) + MARGIN
    return Layout(boxes, labels, routed, edge_labels, stage_labels, max(right, LEGEND_W + 0.6),
                  top[0] + 0.45)


def figure(curriculum, lay: Layout | None = None):
    """A matplotlib Figure of the curriculum (legend of the edge kinds and paradigms below)."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import FancyArrowPatch, Rectangle
    from matplotlib.path import Path

    lay = lay or layout(curriculum)
    kinds = [k for k in EDGE_STYLES if any(e[2] == k for e in lay.edges)]
    present = {p for n in curriculum.order for p in curriculum.info[n].paradigms}
    pars = [p for p in PARADIGM_COLOURS if p in present or p == "SLL"]
    legend_h = 0.12 + 0.15 * max(len(kinds), len(pars))
    fig = Figure(figsize=(lay.width, lay.height + legend_h))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, lay.width)
    ax.set_ylim(-legend_h, lay.height)
    ax.set_axis_off()
    for n, (bx, by, bw, bh) in lay.boxes.items():
        labs = [p for p in curriculum.info[n].paradigms if p != "SLL"] or ["SLL"]
        for k, lab in enumerate(labs):
            ax.add_patch(Rectangle((bx + k * bw / len(labs), by), bw / len(labs), bh, lw=0,
                                   color=PARADIGM_COLOURS[lab], zorder=5))
        ax.add_patch(Rectangle((bx, by), bw, bh, fill=False, lw=0.8, zorder=6))
        ax.text(bx + bw / 2, by + bh / 2, lay.labels[n], ha="center", va="center",
                fontsize=FONT, zorder=7, linespacing=1.1)
    for _, _, kind, _, verts, codes in sorted(lay.edges,
                                              key=lambda e: EDGE_STYLES[e[2]][4]):
        _, colour, style, lw, z = EDGE_STYLES[kind]
        ax.add_patch(FancyArrowPatch(path=Path(verts, codes), arrowstyle="-|>", color=colour,
                                     linestyle=style, lw=lw, zorder=z, shrinkA=0, shrinkB=0,
                                     mutation_scale=6 + 2 * lw, joinstyle="round"))
    for text, px, py, kind in lay.edge_labels:
        colour = EDGE_STYLES[kind][1]
        ax.text(px, py, text, ha="center", va="center", fontsize=FONT - 0.5, color=colour,
                zorder=8, fontweight="bold",
                bbox={"boxstyle": "round,pad=0.12", "fc": "white", "ec": colour, "lw": 0.5})
    for text, px, py in lay.stage_labels:
        ax.text(px, py, text, ha="left", va="center", fontsize=FONT, color="#555555",
                style="italic")
    ax.text(0.5 * lay.width, lay.height - 0.22,
            f"{curriculum.name}: {len(curriculum.layers)} layers in "
            f"{len(lay.stage_labels)} stages, {curriculum.total_trials:,} trials",
            ha="center", va="center", fontsize=FONT + 2)
    mid = 0.5 + (LEGEND_W / 2 - 1.1) / lay.width  # edges left of it, paradigms right
    edges_legend = ax.legend(
        [Line2D([], [], color=EDGE_STYLES[k][1], ls=EDGE_STYLES[k][2],
                lw=EDGE_STYLES[k][3] + 0.3) for k in kinds],
        [EDGE_STYLES[k][0] for k in kinds], loc="lower right", bbox_to_anchor=(mid, 0.0),
        fontsize=FONT, frameon=False, handlelength=2.6, borderaxespad=0.1)
    ax.add_artist(edges_legend)
    ax.legend([Rectangle((0, 0), 1, 1, color=PARADIGM_COLOURS[p]) for p in pars], pars,
              loc="lower left", bbox_to_anchor=(mid + 0.1 / lay.width, 0.0), fontsize=FONT,
              frameon=False, borderaxespad=0.1, title="paradigm", title_fontsize=FONT)
    return fig


def draw(curriculum, path: str, dpi: int = 150):
    """Draw ``curriculum`` (see ``figure``) to a PNG/SVG/PDF file."""
    figure(curriculum).savefig(path, dpi=dpi)


__all__ = ["EDGE_STYLES", "PARADIGM_COLOURS", "Layout", "draw", "edge_list", "figure", "layout"]
