#!/usr/bin/env python3
"""Plots of a SharedAssembly study from DIR/summary.json (written by `sa study`)."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METHODS = ["unilateral", "bilateral", "shared"]
LEVELS = ["novice", "intermediate", "expert"]
COLORS = {"unilateral": "#8c8c8c", "bilateral": "#4c72b0", "shared": "#dd8452"}


def main(out_dir):
    with open(f"{out_dir}/summary.json") as f:
        s = json.load(f)
    tm = s["by_task_method"]
    tasks = sorted({k.split("|")[0] for k in tm})
    methods = [m for m in METHODS if any(k.endswith("|" + m) for k in tm)]
    width = 0.8 / max(1, len(methods))

    # Success rate per task and method.
    fig, ax = plt.subplots(figsize=(8, 4))
    for i, m in enumerate(methods):
        xs = [t_i + (i - (len(methods) - 1) / 2) * width for t_i in range(len(tasks))]
        ys = [100 * tm.get(f"{t}|{m}", {}).get("success_rate", 0) for t in tasks]
        ax.bar(xs, ys, width, label=m, color=COLORS.get(m))
    ax.set_xticks(range(len(tasks)), tasks)
    ax.set_xlabel("task")
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 105)
    ax.legend()
    ax.set_title("Success rate per task and method")
    fig.tight_layout()
    fig.savefig(f"{out_dir}/success_rate.png", dpi=120)
    plt.close(fig)

    # Stage times with IQR bars: t_insert (successful) and t_entire (failures as the limit).
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, key, title in ((axes[0], "t_insert", "guided insertion time t_insert"), (axes[1], "t_entire", "entire time t_entire")):
        for i, m in enumerate(methods):
            xs, med, lo, hi = [], [], [], []
            for t_i, t in enumerate(tasks):
                g = tm.get(f"{t}|{m}")
                if not g or g.get(f"{key}_median_s") is None:
                    continue
                xs.append(t_i + (i - (len(methods) - 1) / 2) * width)
                med.append(g[f"{key}_median_s"])
                lo.append(g[f"{key}_median_s"] - g[f"{key}_q1_s"])
                hi.append(g[f"{key}_q3_s"] - g[f"{key}_median_s"])
            if xs:
                ax.bar(xs, med, width, yerr=[lo, hi], capsize=3, label=m, color=COLORS.get(m))
        ax.set_xticks(range(len(tasks)), tasks)
        ax.set_xlabel("task")
        ax.set_title(title + " (median, IQR)")
    axes[0].set_ylabel("time (s)")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(f"{out_dir}/stage_times.png", dpi=120)
    plt.close(fig)

    # Success and efficiency per level and method.
    lm = s["by_level_method"]
    levels = [l for l in LEVELS if any(k.startswith(l + "|") for k in lm)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, key, label, scale in ((axes[0], "success_rate", "success rate (%)", 100), (axes[1], "efficiency_per_min", "eta_c (successful demos / min)", 1)):
        for i, m in enumerate(methods):
            xs = [l_i + (i - (len(methods) - 1) / 2) * width for l_i in range(len(levels))]
            ys = [scale * (lm.get(f"{l}|{m}", {}).get(key) or 0) for l in levels]
            ax.bar(xs, ys, width, label=m, color=COLORS.get(m))
        ax.set_xticks(range(len(levels)), levels)
        ax.set_ylabel(label)
    axes[0].legend()
    axes[0].set_title("Success rate per experience level")
    axes[1].set_title("Data-collection efficiency per level")
    fig.tight_layout()
    fig.savefig(f"{out_dir}/levels.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
