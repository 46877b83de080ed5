"""SCRAM benchmarks: assignment time against n, and the property table over random instances.

    python scripts/scram_bench.py timing      [--out docs/img/scram_timing.png] [--quick]
    python scripts/scram_bench.py properties  [--instances 1000] [--sizes 5 10 20 50]

``timing`` times one full ``oll.scram.assign`` call (distance matrix included) on uniform
random instances for every method from n = 10 to 1,000, and MMD+MSD^2 further to 5,000;
it prints a table with the log-log slope (the empirical polynomial degree) and plots it.

``properties`` measures the role-assignment property table with the checkers of
``oll.scram`` on two families of random instances per n:

* continuous: agents and targets uniform in a square of area n (unit density), at least
  0.3 apart; point robots and robots of radius 0.1;
* lattice: agents and targets on distinct cells of an integer grid with about 2n cells,
  where exact coincidences (ties, collinear paths, equal arrival times) occur.

Per method it reports the share of instances with optimal makespan (vs the exact
bottleneck value), without collisions, and without any target switch while the robots
move (10 re-assignments over the makespan). Work is spread over the CPU's cores.
"""
import argparse
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np


from oll import scram

RADIUS = 0.1
SEPARATION = 0.3
STEPS = 10


# --------------------------------------------------------------------------- timing


def time_assign(n, method, seed, budget_s=2.0, max_reps=15, min_reps=3):
    """Median wall and CPU time of ``assign`` on fresh instances, within a time budget.

    CPU time (``time.process_time``) is reported next to wall time because the machine may
    be shared: every step here is single-threaded, so CPU time is what the call costs on
    an otherwise idle core, while wall time also counts waiting for the CPU.
    """
    rng = np.random.default_rng(seed)
    wall, cpu = [], []
    while len(wall) < max_reps and (len(wall) < min_reps or sum(wall) < budget_s):
        agents, targets = scram.random_instance(n, rng)
        t0, c0 = time.perf_counter(), time.process_time()
        scram.assign(agents, targets, method, rng=rng)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return float(np.median(wall)), float(np.median(cpu)), len(wall)


def run_timing(args):
    """Time every method over n and plot seconds per assignment on log-log axes."""
    sizes = [10, 20, 50, 100, 200, 500, 1000]
    extra = [2000, 5000] if not args.quick else []
    if args.quick:
        sizes = [10, 50, 100, 300]
    print(f"# CPU: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load average at start {os.getloadavg()[0]:.2f}")
    results = {}
    for method in scram.METHODS:
        ns = sizes + (extra if method == "mmd_msd2" else [])
        results[method] = [(n, *time_assign(n, method, seed=n)) for n in ns]
        for n, wall, cpu, reps in results[method]:
            print(f"{method:9s} n={n:5d}  wall {wall * 1e3:10.2f} ms  cpu {cpu * 1e3:10.2f} ms"
                  f"  (medians of {reps})", flush=True)
    print(f"# load average at end {os.getloadavg()[0]:.2f}")
    print_timing_table(results)
    if args.out:
        plot_timing(results, args.out)
        print(f"wrote {args.out}")
    return results


def slope(points, n_min=100, column=2):
    """Least-squares slope of log time (default: CPU time) against log n for n >= n_min."""
    pts = [(p[0], p[column]) for p in points if p[0] >= n_min]
    if len(pts) < 2:
        return float("nan")
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def print_timing_table(results):
    """Markdown tables (CPU, then wall time): ms per assignment per n, fitted exponent."""
    all_n = sorted({p[0] for pts in results.values() for p in pts})
    for column, name in ((2, "CPU time"), (1, "wall time")):
        print(f"\n{name} per assignment\n")
        print("| method | " + " | ".join(f"n={n}" for n in all_n) + " | slope (n>=100) |")
        print("|---" * (len(all_n) + 2) + "|")
        for method, pts in results.items():
            by_n = {p[0]: p[column] for p in pts}
            cells = [_ms(by_n[n]) if n in by_n else "" for n in all_n]
            print(f"| {method} | " + " | ".join(cells) + f" | {slope(pts, column=column):.2f} |")


def _ms(seconds):
    return f"{seconds * 1e3:.2f} ms" if seconds < 0.1 else f"{seconds:.2f} s"


def plot_timing(results, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method, pts in results.items():
        n = [p[0] for p in pts]
        line, = ax.loglog(n, [p[2] for p in pts], "o-", label=f"{method} (slope {slope(pts):.1f})")
        ax.loglog(n, [p[1] for p in pts], ":", color=line.get_color(), lw=1)
    ax.axhline(1.0, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("robots n")
    ax.set_ylabel("seconds per assignment")
    ax.set_title(f"oll.scram.assign, {os.cpu_count()}-core CPU: CPU time (solid), "
                 "wall time (dotted)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    fig.savefig(out, dpi=110)


# --------------------------------------------------------------------------- properties


def lattice_instance(n, rng):
    """Distinct agents and distinct targets on a grid of about 2n integer cells."""
    grid = int(np.ceil(np.sqrt(2 * n)))
    pick = [rng.choice(grid * grid, size=n, replace=False) for _ in range(2)]
    return [np.stack(np.divmod(p, grid), axis=1).astype(float) for p in pick]


def instance_properties(family, n, seed):
    """Per method: (optimal makespan, no point collision, no radius collision, no switch)."""
    rng = np.random.default_rng([family == "lattice", n, seed])
    if family == "lattice":
        agents, targets = lattice_instance(n, rng)
    else:
        agents, targets = scram.random_instance(n, rng, min_separation=SEPARATION)
    best = scram.bottleneck_value(scram.cdist(agents, targets))
    row = {}
    for method in scram.METHODS:
        r = scram.assign(agents, targets, method, rng=rng)
        optimal = scram.makespan(agents, targets, r) <= best * (1 + 1e-9) + 1e-12
        point = len(scram.collisions(agents, targets, r)) == 0
        sized = len(scram.collisions(agents, targets, r, radius=RADIUS)) == 0
        steady = scram.count_switches(agents, targets, method, steps=STEPS, rng=rng) == 0
        row[method] = (optimal, point, sized, steady)
    return row


def _chunk(job):
    family, n, seeds = job
    return [instance_properties(family, n, s) for s in seeds]


def run_properties(args):
    """Property shares per family, n and method, printed as markdown tables."""
    workers = args.workers or os.cpu_count()
    print(f"# {args.instances} instances per n and family, {workers} worker processes, "
          f"{os.cpu_count()}-core CPU, load average {os.getloadavg()[0]:.2f}")
    t_start = time.perf_counter()
    tables = {}
    with ProcessPoolExecutor(workers) as pool:
        for family in ("continuous", "lattice"):
            for n in args.sizes:
                t0 = time.perf_counter()
                seeds = [(family, n, list(range(s, args.instances, 4 * workers)))
                         for s in range(4 * workers)]
                rows = [row for part in pool.map(_chunk, seeds) for row in part]
                shares = {m: np.mean([row[m] for row in rows], axis=0) for m in scram.METHODS}
                tables[family, n] = shares
                print(f"{family} n={n}: {time.perf_counter() - t0:.1f} s", flush=True)
    print(f"# total {time.perf_counter() - t_start:.0f} s, load average "
          f"{os.getloadavg()[0]:.2f}\n")
    print_property_tables(tables, args.sizes)
    return tables


def print_property_tables(tables, sizes):
    """One markdown table per family: % of instances with each property."""
    columns = {"continuous": ("min. makespan", "no collision (points)",
                              f"no collision (radius {RADIUS})", "dyn. consistent"),
               "lattice": ("min. makespan", "no collision (points)", None, "dyn. consistent")}
    for family, names in columns.items():
        keep = [k for k, name in enumerate(names) if name]
        print(f"\n**{family}** (% of instances)\n")
        print("| method | n | " + " | ".join(names[k] for k in keep) + " |")
        print("|---" * (len(keep) + 2) + "|")
        for method in scram.METHODS:
            for n in sizes:
                share = tables[family, n][method]
                cells = " | ".join(f"{100 * share[k]:.1f}" for k in keep)
                print(f"| {method} | {n} | {cells} |")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    t = sub.add_parser("timing")
    t.add_argument("--out", default="docs/img/scram_timing.png")
    t.add_argument("--quick", action="store_true", help="small sizes only, no 2k/5k")
    p = sub.add_parser("properties")
    p.add_argument("--instances", type=int, default=1000)
    p.add_argument("--sizes", type=int, nargs="+", default=[5, 10, 20, 50])
    p.add_argument("--workers", type=int, default=0)
    args = parser.parse_args(argv)
    if args.what == "timing":
        run_timing(args)
    else:
        run_properties(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
