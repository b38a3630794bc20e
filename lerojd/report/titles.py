"""What the Snakemake report lists each result as: the paper's name and a few words, never the file name (a
table's `_vs_paper` companion says so and sorts right below it), and which caption file it shows."""

from __future__ import annotations

from pathlib import Path

TITLES = {
    "claims": "Claims of the paper: reproduction verdicts",
    "table2_mstm_to_radar": "Table 2: MSTM with a last radar-only step",
    "table3_teachers": "Table 3: the KD teachers",
    "table4_kd": "Table 4: KD students per teacher",
    "table5_dsvt_p": "Table 5: DSVT-P on radar",
    "tableS_kd_per_class": "Table S (supp.): KD students per class",
    "tableS_lidar_sstm_knn": "Table S (supp.): lidar-only SSTM, knn thin-out",
    "tableS_lidar_sstm_random": "Table S (supp.): lidar-only SSTM, random thin-out",
    "tableS_lidar_sstm_voxel": "Table S (supp.): lidar-only SSTM, voxel thin-out",
    "tableS_voxel_rcnn": "Table S (supp.): Voxel R-CNN on radar",
    "fig3_mstm_vs_sstm_differences": "Fig. 3's differences: MSTM - SSTM with 95 % CIs",
    "fig2_thinout_examples": "Fig. 2: thin-out examples",
    "fig3_mstm_vs_sstm": "Fig. 3: MSTM vs SSTM over the lidar fractions",
    "example_frame": "Example frame: lidar, radar and boxes in BEV",
    "qualitative_bev": "Qualitative: ground truth and radar-only detections",
    "metrics": "All test and val AP (metrics.csv)",
}


def result_title(path: str) -> str:
    """The report's title of a result file; a table added later shows its name until it gets a title here."""
    name = Path(path).stem
    base = name.removesuffix("_vs_paper")
    title = TITLES.get(base, base)
    return f"{title}, beside the paper" if name != base else title


def caption_name(path: str) -> str:
    """The caption file (workflow/report/<name>.rst) of a table and of its `_vs_paper` companion; one for the
    lidar-SSTM tables of every strategy."""
    name = Path(path).stem.removesuffix("_vs_paper")
    return "tableS_lidar_sstm" if name.startswith("tableS_lidar_sstm_") else name
