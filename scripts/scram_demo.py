"""Formation demo: kinematic robots move from random starts into a formation.

    python scripts/scram_demo.py [--n 25] [--formation grid|ring] [--seed 6] [--mp4]

Every role-assignment method of ``oll.scram`` drives the same robots (discs of radius
``--radius``, equal constant speed, straight lines, no physics) from the same random starts
to the same formation; the assignment is re-run after every step, as a team would do while
moving. Like the SCRAM video: robots are yellow and turn red once they touch another robot,
paths are purple and turn light blue once a robot has switched targets, and a panel's
background turns green when all of its robots have arrived (makespan completed).

Writes ``docs/img/scram_demo.png`` (final paths) and ``docs/img/scram_demo.gif`` (and, with
``--mp4``, ``docs/img/scram_demo.mp4``), and prints per method the time to complete the
formation, how many robots collided and how many target switches happened.
"""
import argparse
import os
import sys

import numpy as np


from oll import scram

FIELD = 10.0
COLORS = {"robot": "#f2c500", "hit": "#d62728", "path": "#7b3294", "switched": "#7fd3f7",
          "target": "#2ca02c", "done": "#d9f2d9"}


def formation(kind, n):
    """Target positions: a ring, or a near-square grid, centred in the field."""
    c = FIELD / 2
    if kind == "ring":
        angle = 2 * np.pi * np.arange(n) / n
        return np.stack([c + 3.0 * np.cos(angle), c + 3.0 * np.sin(angle)], axis=1)
    cols = int(np.ceil(np.sqrt(n)))
    k = np.arange(n)
    return np.stack([c + 1.2 * (k % cols - (cols - 1) / 2),
                     c + 1.2 * (k // cols - (cols - 1) / 2)], axis=1)


def run_method(method, agents, targets, step, max_steps, radius, seed):
    """Closed-loop run of one method; per-frame positions, hit and switch flags."""
    traj, plan = scram.simulate(agents, targets, method, max_steps=max_steps,
                                step_length=step, rng=np.random.default_rng(seed))
    switched = np.zeros(plan.shape, dtype=bool)
    switched[1:] = np.logical_or.accumulate(plan[1:] != plan[:-1], axis=0)
    hit = np.zeros(plan.shape, dtype=bool)
    for k in range(1, len(traj)):                 # exact closest approach within each step
        sep = scram.min_separations(traj[k - 1], traj[k], np.arange(len(agents)))
        hit[k] = hit[k - 1] | (sep < 2 * radius).any(axis=1)
    arrived = np.all(np.isclose(traj[-1], targets[plan[-1]]), axis=1).all()
    return {"traj": traj, "plan": plan, "switched": switched, "hit": hit,
            "done_frame": len(traj) - 1 if arrived else None,
            "switches": int((plan[1:] != plan[:-1]).sum())}


def summary(method, run, step):
    done = run["done_frame"]
    when = f"{done * step:5.2f}" if done is not None else "  not"
    return (f"{method:9s} formation complete at t = {when}   collided robots "
            f"{int(run['hit'][-1].sum()):2d}   target switches {run['switches']:3d}")


def setup_axes(fig, targets, radius):
    """One panel per method with the targets drawn; returns the axes."""
    axes = fig.subplots(2, 3).ravel()
    for ax in axes:
        ax.set_xlim(0, FIELD)
        ax.set_ylim(0, FIELD)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.scatter(targets[:, 0], targets[:, 1], marker="s", s=30, c=COLORS["target"],
                   zorder=1)
        ax.set_title(" ", fontsize=9)          # reserve room before tight_layout
    return axes


def path_segments(run, k, i):
    """Robot i's path up to frame k, split into (before switching, after switching)."""
    xy = run["traj"][: k + 1, i]
    flags = run["switched"][: k + 1, i]
    if not flags.any():
        return xy, xy[:0]
    first = int(np.argmax(flags))          # first frame that moves towards a new target
    return xy[: first + 1], xy[first:]


def draw_static(runs, targets, radius, step, out):
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    fig = plt.figure(figsize=(10.5, 7.2))
    axes = setup_axes(fig, targets, radius)
    for ax, (method, run) in zip(axes, runs.items()):
        k = len(run["traj"]) - 1
        for i in range(run["traj"].shape[1]):
            before, after = path_segments(run, k, i)
            ax.plot(before[:, 0], before[:, 1], color=COLORS["path"], lw=1)
            if len(after):
                ax.plot(after[:, 0], after[:, 1], color=COLORS["switched"], lw=1.5)
            color = COLORS["hit"] if run["hit"][k, i] else COLORS["robot"]
            ax.add_patch(Circle(run["traj"][k, i], radius, fc=color, ec="k", lw=0.5))
            ax.add_patch(Circle(run["traj"][0, i], radius, fc="none", ec="grey", lw=0.5))
        if run["done_frame"] is not None:
            ax.set_facecolor(COLORS["done"])
        ax.set_title(title(method, run, k, step), fontsize=9)
    fig.suptitle("SCRAM formation demo: grey = start, yellow/red = end (red: collided), "
                 "light blue = path after a target switch", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


def title(method, run, k, step):
    done = run["done_frame"] is not None and k >= run["done_frame"]
    state = f"done t={run['done_frame'] * step:.1f}" if done else f"t={k * step:.1f}"
    hits = int(run["hit"][min(k, len(run["hit"]) - 1)].sum())
    return f"{method}: {state}, collided {hits}"


def animate(runs, targets, radius, step, n_frames, outs, fps):
    """Render every frame with matplotlib and write GIF/MP4 with imageio."""
    import imageio.v2 as imageio
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    fig = plt.figure(figsize=(9, 6.2))
    axes = setup_axes(fig, targets, radius)
    n = len(targets)
    art = {}
    for ax, method in zip(axes, runs):
        art[method] = {
            "before": [ax.plot([], [], color=COLORS["path"], lw=1)[0] for _ in range(n)],
            "after": [ax.plot([], [], color=COLORS["switched"], lw=1.5)[0] for _ in range(n)],
            "discs": [ax.add_patch(Circle((0, 0), radius, ec="k", lw=0.5)) for _ in range(n)],
            "ax": ax}
    fig.tight_layout()
    frames = []
    for f in range(n_frames):
        for method, run in runs.items():
            k = min(f, len(run["traj"]) - 1)
            a = art[method]
            for i in range(n):
                before, after = path_segments(run, k, i)
                a["before"][i].set_data(before[:, 0], before[:, 1])
                a["after"][i].set_data(after[:, 0], after[:, 1])
                a["discs"][i].center = run["traj"][k, i]
                a["discs"][i].set_facecolor(COLORS["hit"] if run["hit"][k, i]
                                            else COLORS["robot"])
            finished = run["done_frame"] is not None and f >= run["done_frame"]
            a["ax"].set_facecolor(COLORS["done"] if finished else "white")
            a["ax"].set_title(title(method, run, k, step), fontsize=9)
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    plt.close(fig)
    for out in outs:
        if out.endswith(".gif"):
            imageio.mimsave(out, frames, duration=1000 / fps, loop=0)
        else:
            imageio.mimsave(out, frames, fps=fps, macro_block_size=1)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=25)
    parser.add_argument("--formation", choices=("ring", "grid"), default="grid")
    parser.add_argument("--seed", type=int, default=6)
    parser.add_argument("--radius", type=float, default=0.2)
    parser.add_argument("--steps", type=int, default=40, help="frames per optimal makespan")
    parser.add_argument("--fps", type=float, default=12)
    parser.add_argument("--out-dir", default="docs/img")
    parser.add_argument("--mp4", action="store_true")
    parser.add_argument("--no-gif", action="store_true")
    args = parser.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    agents = scram.random_instance(args.n, rng, side=FIELD, min_separation=4 * args.radius)[0]
    targets = formation(args.formation, args.n)
    step = scram.bottleneck_value(scram.cdist(agents, targets)) / args.steps
    runs = {m: run_method(m, agents, targets, step, 3 * args.steps, args.radius, args.seed)
            for m in scram.METHODS}
    for method, run in runs.items():
        print(summary(method, run, step))

    import matplotlib
    matplotlib.use("Agg")
    os.makedirs(args.out_dir, exist_ok=True)
    png = os.path.join(args.out_dir, "scram_demo.png")
    draw_static(runs, targets, args.radius, step, png)
    outs = [] if args.no_gif else [os.path.join(args.out_dir, "scram_demo.gif")]
    if args.mp4:
        outs.append(os.path.join(args.out_dir, "scram_demo.mp4"))
    finished = [r["done_frame"] for r in runs.values() if r["done_frame"] is not None]
    n_frames = min(3 * args.steps, max(finished, default=args.steps) + 8)
    if outs:
        animate(runs, targets, args.radius, step, n_frames, outs, args.fps)
    print("wrote", ", ".join([png] + outs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
