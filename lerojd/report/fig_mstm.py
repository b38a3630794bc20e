"""Paper Fig. 3: MSTM against SSTM over the lidar fractions, per thin-out strategy (from metrics.csv).

Columns: strategies (knn, random, voxel, as the paper); rows: regions (entire, which is what the
paper's figure plots, then SR and MR). Four curves per panel: L / RL (dashed / solid) x MSTM / SSTM
(blue / red), the mean over seeds with a band of +- one std when there are several seeds; the paper's
published curves are thin dotted lines in the same colours (Fig. 3 for entire; its supplementary
per-fraction tables give L^SSTM at SR and MR for knn and random). A fraction-1 point is the shared
first stage (`sstm-<M>-f1`), the same run for both methods.
"""

from __future__ import annotations

import os
import re

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from lerojd.report.cells import REGION_NAMES, REGION_ORDER
from lerojd.report.figures import fit_legend, save_figure
from lerojd.report.html import HtmlTable, code, render_page
from lerojd.report.paper import paper_curves, paper_table

STRATEGY_TITLES = {"knn": "k-nearest neighbour", "random": "random", "voxel": "voxel-based"}
PANEL_ORDER = ("knn", "random", "voxel")
ROWS = REGION_ORDER
ROW_LABELS = {"entire": "entire area", "sr": "SR (0-30 m)", "mr": "MR (30-50 m)"}
COLOURS = {"mstm": "tab:blue", "sstm": "tab:red"}
STYLES = {"L": "--", "RL": "-"}
PAPER_MARKERS = {"L": "x", "RL": "^"}  # the paper's curves are all dotted; a marker tells L from RL


def curve_experiment(modality: str, method: str, strategy: str, den: int) -> str:
    if den == 1:
        return f"sstm-{modality}-f1"
    return f"{method}-{modality}-{strategy}-f{den}"


def curves(metrics: pd.DataFrame, strategies, dens, detector: str = "pointpillars") -> pd.DataFrame:
    """Tidy (region, strategy, modality, method, fraction, mean, std, seeds) of test 3D mAP."""
    sel = metrics[(metrics["split"] == "test") & (metrics["kind"] == "3d") & (metrics["class"] == "mAP")
                  & (metrics["detector"] == detector)]
    stats = sel.groupby(["experiment", "region"])["AP"].agg(["mean", "std", "count"])
    records = []
    for region in ROWS:
        for strategy in strategies:
            for modality in ("L", "RL"):
                for method in ("mstm", "sstm"):
                    for den in dens:
                        key = (curve_experiment(modality, method, strategy, den), region)
                        if key in stats.index:
                            row = stats.loc[key]
                            records.append({"region": region, "strategy": strategy, "modality": modality,
                                            "method": method, "fraction": den, "mean": row["mean"],
                                            "std": row["std"], "seeds": int(row["count"])})
    return pd.DataFrame(records, columns=["region", "strategy", "modality", "method", "fraction", "mean", "std",
                                          "seeds"])


def _paper_lines(region: str, strategy: str) -> list[tuple[str, str, list[int], list[float]]]:
    """(modality, method, fractions, values) of the paper's curves for one panel."""
    fig = paper_curves()
    out = []
    if region == fig["region"] and strategy in fig["curves"]:
        for name, values in fig["curves"][strategy].items():
            modality, method = name.split("-")
            out.append((modality, method, fig["fractions"], values))
    elif region in ("sr", "mr"):
        table = paper_table(f"tableS_lidar_sstm_{strategy}")
        if table:
            dens = [1] + [2**k for k in range(1, 9)]
            values = [table.get(curve_experiment("L", "sstm", strategy, d), {}).get(("mAP", region)) for d in dens]
            pairs = [(d, v) for d, v in zip(dens, values, strict=True) if v is not None]
            if pairs:
                out.append(("L", "sstm", [d for d, _ in pairs], [v for _, v in pairs]))
    return out


def render(data: pd.DataFrame, out_png: str | os.PathLike, out_pdf: str | os.PathLike) -> None:
    save_figure(figure(data), out_png, out_pdf)


def figure(data: pd.DataFrame) -> Figure:
    """Fig. 3 of the tidy curves (`curves`): a row per region, a column per strategy, the legend below."""
    strategies = [s for s in PANEL_ORDER if s in set(data["strategy"])] + sorted(
        set(data["strategy"]) - set(PANEL_ORDER))
    fig = Figure(figsize=(4.0 * len(strategies) + 0.6, 3.1 * len(ROWS) + 0.6), layout="constrained")
    axes = fig.subplots(len(ROWS), len(strategies), squeeze=False, sharex=True, sharey="row")
    # The axis spans the study's own fractions (a quick study stops at 1/4); the paper's curves are cut there.
    dens = sorted({int(d) for d in data["fraction"]}) or [2**k for k in range(9)]
    for r, region in enumerate(ROWS):
        for c, strategy in enumerate(strategies):
            ax = axes[r, c]
            for modality, method, fractions, values in _paper_lines(region, strategy):
                shown = [(f, v) for f, v in zip(fractions, values, strict=True) if f <= dens[-1]]
                ax.plot(np.log2([f for f, _ in shown]), [v for _, v in shown], color=COLOURS[method], ls=":",
                        lw=0.9, alpha=0.9, marker=PAPER_MARKERS[modality], ms=3, mew=0.6, mfc="none")
            panel = data[(data["region"] == region) & (data["strategy"] == strategy)]
            if panel.empty:
                ax.text(0.5, 0.5, "no run of this study", transform=ax.transAxes, ha="center", va="center",
                        fontsize=8, color="0.4")
            for (modality, method), line in panel.groupby(["modality", "method"]):
                line = line.sort_values("fraction")
                x = np.log2(line["fraction"].to_numpy(dtype=float))
                mean, std = line["mean"].to_numpy(dtype=float), line["std"].to_numpy(dtype=float)
                ax.plot(x, mean, color=COLOURS[method], ls=STYLES[modality], lw=1.6, marker="o", ms=3,
                        label=f"{modality}$^{{{method.upper()}}}$")
                if np.isfinite(std).any():
                    ax.fill_between(x, mean - np.nan_to_num(std), mean + np.nan_to_num(std), color=COLOURS[method],
                                    alpha=0.12, linewidth=0)
            ax.set_xticks(np.log2(dens), [f"1/{d}" if d > 1 else "1" for d in dens], fontsize=7)
            ax.set_xlim(-0.25, np.log2(dens[-1]) + 0.25)
            ax.grid(alpha=0.3)
            ax.set_ylim(bottom=0)
            ax.set_ylim(top=max(ax.get_ylim()[1], 1.0))  # all-zero curves (a tiny study) get a readable 0-1 % axis
            if r == 0:
                ax.set_title(STRATEGY_TITLES.get(strategy, strategy), fontsize=10)
            if c == 0:
                ax.set_ylabel(f"{ROW_LABELS[region]}\n3D mAP [%]", fontsize=9)
            if r == len(ROWS) - 1:
                ax.set_xlabel("fraction of the lidar point cloud (log2)", fontsize=8)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    for modality, marker in PAPER_MARKERS.items():  # dotted, in the colour of its method (the caption says so)
        handles.append(Line2D([], [], color="0.3", ls=":", lw=0.9, marker=marker, ms=3, mfc="none"))
        labels.append(f"paper {modality}")
    fit_legend(fig, handles, labels)
    return fig


def _stage_key(experiment: str) -> tuple[str, int]:
    """Sort key of an MSTM stage id: its chain, then its fraction as a number (f2 before f16)."""
    match = re.fullmatch(r"(.*)-f(\d+)", experiment)
    return (match.group(1), int(match.group(2))) if match else (experiment, 0)


def differences(bootstrap: pd.DataFrame, detector: str = "pointpillars") -> tuple[list[tuple], int]:
    """([(stage, baseline, region name, 'diff [lo, hi]', excludes 0)], resamples) of the Fig. 3 comparisons:
    stages in chain order, regions entire, SR, MR."""
    sel = bootstrap[(bootstrap["comparison"] == "fig3") & (bootstrap["class"] == "mAP") & (bootstrap["kind"] == "3d")
                    & (bootstrap["detector"] == detector) & bootstrap["region"].isin(REGION_ORDER)]
    order = sel.assign(stage=sel["experiment"].map(_stage_key), at=sel["region"].map(REGION_ORDER.index))
    rows = [(r["experiment"], r["baseline"], REGION_NAMES[r["region"]],
             f"{r['diff']:+.1f} [{r['ci_low']:+.1f}, {r['ci_high']:+.1f}]", r["ci_low"] > 0 or r["ci_high"] < 0)
            for _, r in order.sort_values(["stage", "at"]).iterrows()]
    return rows, int(sel["resamples"].iloc[0]) if len(sel) else 0


DIFFERENCES_TITLE = "Fig. 3 differences: MSTM - SSTM"


def _differences_note(resamples: int) -> str:
    return (f"Test 3D mAP [%] of each MSTM stage minus the SSTM on the same data; paired bootstrap over test "
            f"frames (and seeds), {resamples} resamples, 95 % CI; * = the interval excludes 0.")


def differences_markdown(bootstrap: pd.DataFrame, detector: str = "pointpillars") -> str:
    """MSTM - SSTM mAP per stage with paired-bootstrap 95 % CIs; * marks intervals that exclude 0."""
    rows, resamples = differences(bootstrap, detector)
    lines = ["| MSTM stage | SSTM baseline | region | MSTM - SSTM [95% CI] |", "|---|---|---|---|"]
    lines += [f"| `{stage}` | `{base}` | {region} | {text}{' *' if excludes else ''} |"
              for stage, base, region, text, excludes in rows]
    return f"**{DIFFERENCES_TITLE}**\n\n{_differences_note(resamples)}\n\n" + "\n".join(lines) + "\n"


def differences_html(bootstrap: pd.DataFrame, detector: str = "pointpillars") -> str:
    """The same table as one HTML page (what the report shows), a rule between stages."""
    rows, resamples = differences(bootstrap, detector)
    body = [(code(stage), [code(base), region, text + (" *" if excludes else "")])
            for stage, base, region, text, excludes in rows]
    breaks = [i for i in range(1, len(rows)) if rows[i][0] != rows[i - 1][0]]
    return render_page(HtmlTable(DIFFERENCES_TITLE, _differences_note(resamples),
                                 ["MSTM stage", "SSTM baseline", "region", "MSTM − SSTM [95 % CI]"], body,
                                 breaks=breaks))
