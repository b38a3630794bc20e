"""Fig. 3's data (lerojd/report/fig_mstm.py): test mAP curves with the shared fraction-1 first stage, and the
MSTM - SSTM differences starred when their interval excludes 0."""

from __future__ import annotations

import pandas as pd

from lerojd.report.fig_mstm import curves, differences_markdown


def metric(experiment, region, ap, split="test", seed=0):
    return {"experiment": experiment, "detector": "pointpillars", "split": split, "region": region, "class": "mAP",
            "kind": "3d", "AP": ap, "seed": seed}


def test_curves_take_test_map_and_share_the_first_stage():
    rows = [metric("sstm-L-f1", "entire", 40.0), metric("sstm-L-f1", "entire", 44.0, seed=1),
            metric("mstm-L-voxel-f2", "entire", 38.0), metric("sstm-L-voxel-f2", "entire", 35.0),
            metric("mstm-L-voxel-f2", "entire", 99.0, split="val")]
    data = curves(pd.DataFrame(rows), ["voxel"], [1, 2])
    entire = data[data["region"] == "entire"].set_index(["method", "fraction"])
    assert entire.loc[("mstm", 1), "mean"] == entire.loc[("sstm", 1), "mean"] == 42.0  # one run for both
    assert entire.loc[("mstm", 1), "seeds"] == 2
    assert entire.loc[("mstm", 2), "mean"] == 38.0 and entire.loc[("sstm", 2), "mean"] == 35.0


def test_differences_star_intervals_that_exclude_zero():
    rows = [{"comparison": "fig3", "detector": "pointpillars", "experiment": e, "baseline": "b", "region": "entire",
             "class": "mAP", "kind": "3d", "diff": d, "ci_low": lo, "ci_high": hi, "resamples": 50, "seeds": 1}
            for e, d, lo, hi in (("a-up", 2.0, 0.5, 3.5), ("b-down", -2.0, -3.0, -0.2), ("c-zero", 0.5, -1.0, 2.0))]
    text = differences_markdown(pd.DataFrame(rows))
    lines = {line.split("`")[1]: line for line in text.splitlines() if line.startswith("| `")}
    assert lines["a-up"].rstrip(" |").endswith("*")
    assert lines["b-down"].rstrip(" |").endswith("*")
    assert not lines["c-zero"].rstrip(" |").endswith("*")
    assert "50 resamples" in text


def test_the_axis_spans_the_studys_fractions_and_cuts_the_papers_curves_there():
    import numpy as np

    from lerojd.report.fig_mstm import figure

    rows = [metric(e, region, ap) for region in ("entire", "sr", "mr")
            for e, ap in (("sstm-L-f1", 40.0), ("mstm-L-voxel-f2", 38.0), ("sstm-L-voxel-f2", 35.0),
                          ("mstm-L-voxel-f4", 30.0), ("sstm-L-voxel-f4", 31.0))]
    fig = figure(curves(pd.DataFrame(rows), ["voxel"], [1, 2, 4]))
    top, bottom = fig.axes[0], fig.axes[2]  # rows entire, SR, MR; the bottom one carries the tick labels
    assert [t.get_text() for t in bottom.get_xticklabels()] == ["1", "1/2", "1/4"]
    assert top.get_xlim()[1] < np.log2(8)
    paper = [line for line in top.get_lines() if line.get_linestyle() == ":"]
    assert paper and all(max(line.get_xdata()) == np.log2(4) for line in paper)  # the paper's voxel curves, cut
