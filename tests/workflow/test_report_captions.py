"""The report's texts (workflow/report/*.rst: Jinja templates over the config, then reStructuredText) render
as Snakemake renders them, without a single docutils warning, for the default and the paper config; they
say what the config built (denominators, seeds, rows) and show no stray markup."""

from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml
from docutils.core import publish_parts
from jinja2 import Environment
from snakemake.report import Category
from snakemake.utils import update_config

from tests.support.workflow_helpers import REPO

CAPTIONS = sorted((REPO / "workflow/report").glob("*.rst"))
RESULTS = {"Claims": ["claims.html"], "Data": ["metrics.csv"],
           "Figures": ["example_frame.png", "fig2_thinout_examples.png", "fig3_mstm_vs_sstm.png",
                       "qualitative_bev.png"],
           "Tables": ["fig3_mstm_vs_sstm_differences.html", "table2_mstm_to_radar.html", "table5_dsvt_p.html"]}


def config(*files: str) -> dict:
    out = {}
    for name in files:
        update_config(out, yaml.safe_load((REPO / name).read_text()))
    return out


def title(name: str) -> str:
    return f"Title of {name.split('.')[0]}"


def result(name: str) -> SimpleNamespace:
    """A result as the report hands it to a caption: its file name and its labels (the rules give a title)."""
    return SimpleNamespace(target=name, labels={"title": title(name)})


def render(caption: Path, cfg: dict) -> str:
    """The caption's HTML, as snakemake.report renders it (its Jinja environment, the link targets it
    appends for every category and result, docutils' html writer), any docutils warning an error."""
    files = [result(name) for names in RESULTS.values() for name in names]
    categories = {Category(cat): {Category(None): [result(n) for n in names]} for cat, names in RESULTS.items()}
    links = "\n\n" + "".join(f".. _{c}: javascript:app.showCategory('{c}')\n" for c in RESULTS) + "".join(
        f".. _{f.target}: javascript:app.showResultInfo('{f.target}')\n" for f in files)
    snakemake = SimpleNamespace(config=cfg, params=SimpleNamespace(experiments=["sstm-R", "mstm-RL-voxel-f16-R"]))
    text = Environment(trim_blocks=True, lstrip_blocks=True).from_string(caption.read_text() + links).render(
        snakemake=snakemake, categories=categories, files=files)
    return publish_parts(text, writer="html", settings_overrides={"halt_level": 2, "report_level": 2})["body"]


def text_of(html: str) -> str:
    return " ".join(re.sub(r"<[^>]+>", " ", html).split())


@pytest.mark.parametrize("files", [("config/config.yaml",), ("config/config.yaml", "config/paper.yaml")],
                         ids=["default", "paper"])
@pytest.mark.parametrize("caption", CAPTIONS, ids=lambda p: p.name)
def test_every_caption_renders_without_a_warning_or_stray_markup(caption, files):
    html = render(caption, config(*files))
    assert text_of(html)
    assert "*" not in text_of(html) and "`" not in text_of(html)  # no emphasis or role markup left over


def test_captions_say_what_the_config_built():
    cfg = config("config/config.yaml")
    cfg["experiments"]["mstm_to_radar"]["denominator"] = 4
    cfg["seeds"] = [0, 1, 2]
    cfg["per_detector"]["dsvt_p"]["experiments"] = ["sstm-R", "mstm-RL-voxel-f4-R"]
    table2 = text_of(render(REPO / "workflow/report/table2_mstm_to_radar.rst", cfg))
    assert "1-1/4" in table2 and "1/16" not in table2 and "mean ± std over 3 seeds" in table2
    table5 = text_of(render(REPO / "workflow/report/table5_dsvt_p.rst", cfg))
    assert "sstm-R, mstm-RL-voxel-f4-R" in table5 and "config/models/dsvt_p.yaml" in table5
    kd = text_of(render(REPO / "workflow/report/table4_kd.rst", cfg))
    assert "RL MSTM 1-1/4 / vox → R" in kd  # sub- and superscripts as HTML
    cfg["seeds"] = [0]
    assert "one seed" in text_of(render(REPO / "workflow/report/fig3.rst", cfg))
    # Fig. 3's caption links the table of its differences, which is in the report beside it
    assert "javascript:app.showResultInfo('fig3_mstm_vs_sstm_differences.html')" in render(
        REPO / "workflow/report/fig3.rst", cfg)


def test_the_landing_text_links_every_result():
    html = render(REPO / "workflow/report/workflow.rst", config("config/config.yaml"))
    for category, names in RESULTS.items():
        assert f"javascript:app.showCategory('{category}')" in html
        for name in names:  # linked under its title, not its file name
            link = rf"""<a [^>]*href="javascript:app.showResultInfo\('{re.escape(name)}'\)"[^>]*>{title(name)}</a>"""
            assert re.search(link, html), name
    assert "PointPillars, DSVT-P, Voxel R-CNN on the generated mini-VoD (400 frames)" in text_of(html)


def test_every_report_caption_of_the_rules_exists():
    rules = "\n".join(p.read_text() for p in (REPO / "workflow/rules").glob("*.smk"))
    named = set(re.findall(r'caption=f?"\.\./report/([\w{}()]+)\.rst"', rules))
    fixed = {n for n in named if "{" not in n}
    assert fixed and all((REPO / f"workflow/report/{n}.rst").is_file() for n in fixed)
    # the tables' captions are chosen per table (lerojd.report.titles.caption_name): one per paper table
    for table in ("table2_mstm_to_radar", "table3_teachers", "table4_kd", "tableS_kd_per_class",
                  "tableS_lidar_sstm", "table5_dsvt_p", "tableS_voxel_rcnn"):
        assert (REPO / f"workflow/report/{table}.rst").is_file(), table
