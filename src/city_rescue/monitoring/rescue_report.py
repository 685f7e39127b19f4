"""Markdown report with PNG plots of rescue trials, rescue modes side by side.

A trial is a flat dict: mode, map, class (expected distress name), tile (straight,
curve, intersection, off_road), success (bool), time_s (detection or rescue start
to lane following; None unless success), collisions (int). scripts/scenarios and
tools/bench_rescue both write their trials through this module, so the two are
read the same way: success rate and rescue-time distribution (median, p95, box
plot) per distress class, per tile kind and per map, one column per mode, on the
same seeds.
"""
import math
import os

GROUPS = (("class", "distress class"), ("tile", "tile kind"), ("map", "map"))


def percentile(values, q):
    """Linear-interpolated percentile (q in [0, 100]) of a non-empty list; None when empty."""
    if not values:
        return None
    ordered = sorted(values)
    position = (len(ordered) - 1) * q / 100.0
    low = int(math.floor(position))
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (position - low)


def summarize(trials, key):
    """{(group value, mode): {trials, successes, rate, median_s, p95_s, collisions}}."""
    cells = {}
    for trial in trials:
        cells.setdefault((str(trial[key]), trial["mode"]), []).append(trial)
    summary = {}
    for cell, members in cells.items():
        times = [t["time_s"] for t in members if t["success"] and t["time_s"] is not None]
        successes = sum(1 for t in members if t["success"])
        summary[cell] = {"trials": len(members), "successes": successes,
                         "rate": successes / len(members), "median_s": percentile(times, 50),
                         "p95_s": percentile(times, 95),
                         "collisions": sum(t.get("collisions", 0) for t in members),
                         "times": times}
    return summary


def _fmt(value, pattern="%.1f"):
    return "-" if value is None else pattern % value


def markdown_table(trials, key, modes):
    summary = summarize(trials, key)
    names = sorted({cell[0] for cell in summary})
    header = ["%s" % key] + ["%s: success, median s, p95 s" % mode for mode in modes]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name in names:
        row = [name]
        for mode in modes:
            cell = summary.get((name, mode))
            if cell is None:
                row.append("-")
                continue
            row.append("%d/%d (%.0f %%), %s, %s%s" % (
                cell["successes"], cell["trials"], 100.0 * cell["rate"], _fmt(cell["median_s"]),
                _fmt(cell["p95_s"]),
                ", %d collisions" % cell["collisions"] if cell["collisions"] else ""))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def _plot(trials, key, label, modes, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    summary = summarize(trials, key)
    names = sorted({cell[0] for cell in summary})
    figure, (rates, times) = plt.subplots(1, 2, figsize=(max(8.0, 1.6 * len(names) * len(modes)), 4.2))
    width = 0.8 / max(1, len(modes))
    for k, mode in enumerate(modes):
        offsets = [i + (k - (len(modes) - 1) / 2.0) * width for i in range(len(names))]
        values = [100.0 * summary[(n, mode)]["rate"] if (n, mode) in summary else 0.0 for n in names]
        rates.bar(offsets, values, width, label=mode)
        data = [summary[(n, mode)]["times"] if (n, mode) in summary else [] for n in names]
        present = [(o, d) for o, d in zip(offsets, data) if d]
        if present:
            boxes = times.boxplot([d for _, d in present], positions=[o for o, _ in present],
                                  widths=width * 0.9, patch_artist=True, manage_ticks=False)
            colour = "C%d" % k
            for box in boxes["boxes"]:
                box.set_facecolor(colour)
                box.set_alpha(0.6)
    for axis in (rates, times):
        axis.set_xticks(range(len(names)))
        axis.set_xticklabels(names, rotation=20, ha="right", fontsize=8)
    rates.set_ylabel("success %")
    rates.set_ylim(0, 105)
    rates.axhline(99.0, color="grey", linestyle=":", linewidth=1)
    rates.legend(fontsize=8, loc="lower left")
    rates.set_title("success rate per %s" % label)
    times.set_ylabel("rescue time s (successes)")
    times.set_title("rescue time per %s" % label)
    for limit in (4.0, 8.0):
        times.axhline(limit, color="grey", linestyle=":", linewidth=1)
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)


def write_report(trials, markdown_path, title, notes=()):
    """Write the markdown report and its PNGs (beside it, named after it); returns the text."""
    modes = sorted({t["mode"] for t in trials})
    base = os.path.splitext(markdown_path)[0]
    directory = os.path.dirname(os.path.abspath(markdown_path))
    os.makedirs(directory, exist_ok=True)
    lines = ["# %s" % title, ""]
    lines.extend(notes)
    if notes:
        lines.append("")
    for mode in modes:
        mine = [t for t in trials if t["mode"] == mode]
        times = [t["time_s"] for t in mine if t["success"] and t["time_s"] is not None]
        successes = sum(1 for t in mine if t["success"])
        lines.append("- **%s**: %d/%d rescued (%.1f %%), median %s s, p95 %s s, %d collisions"
                     % (mode, successes, len(mine), 100.0 * successes / max(1, len(mine)),
                        _fmt(percentile(times, 50)), _fmt(percentile(times, 95)),
                        sum(t.get("collisions", 0) for t in mine)))
    lines.append("")
    for key, label in GROUPS:
        if not trials:
            break
        png = "%s_%s.png" % (base, key)
        _plot(trials, key, label, modes, png)
        lines.extend(["## Per %s" % label, "", markdown_table(trials, key, modes), "",
                      "![%s](%s)" % (label, os.path.basename(png)), ""])
    text = "\n".join(lines)
    with open(markdown_path, "w") as stream:
        stream.write(text)
    return text
