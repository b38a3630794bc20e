# Mutants of lerojd/report/, keyed by the module they change (benchmarks/mutations.py runs them; docs/conventions.md,
# section 11). Each is one bug a refactor could make: `old`, a snippet that occurs exactly once in the module, is
# replaced by `new`; `tests` should then fail; `breaks` names the behaviour it breaks. Adding a mutant is one entry.

lerojd/report/aggregate.py:
- name: aggregate-every-detector-for-every-experiment
  breaks: every detector is expected to have run every experiment
  old: 'for detector in exp.get("detectors", manifest["detectors"]):'
  new: 'for detector in manifest["detectors"]:'
  tests: [tests/report/test_aggregate.py]
- name: aggregate-val-from-test
  breaks: the val rows hold the training's own test AP
  old: (("test", test, test_path), ("val", train.get("val") or {}, train_path))
  new: (("test", test, test_path), ("val", train.get("test") or {}, train_path))
  tests: [tests/report/test_aggregate.py]
- name: aggregate-accepts-nan
  breaks: a NaN AP reaches the tables
  old: 'if not isinstance(ap, int | float) or not math.isfinite(ap):'
  new: 'if not isinstance(ap, int | float):'
  tests: [tests/report/test_aggregate.py]
lerojd/report/bootstrap.py:
- name: bootstrap-90-percent-interval
  breaks: the interval's lower end is the 5th percentile
  old: '"ci_low": float(np.percentile(draws[key], 2.5)),'
  new: '"ci_low": float(np.percentile(draws[key], 5.0)),'
  tests: [tests/report/test_reporting.py]
- name: bootstrap-one-seed-per-resample
  breaks: each resample draws one of A's seeds instead of as many as A has
  old: seeds_a = rng.integers(0, len(runs_a), size=len(runs_a))
  new: seeds_a = rng.integers(0, len(runs_a), size=1)
  tests: [tests/report/test_reporting.py]
- name: bootstrap-difference-reversed
  breaks: the point estimate is B - A
  old: '{"diff": point_a[key] - point_b[key],'
  new: '{"diff": point_b[key] - point_a[key],'
  tests: [tests/report/test_reporting.py]
lerojd/report/cells.py:
- name: ranks-lowest-first
  breaks: the lowest AP of a column is marked best
  old: distinct = sorted({v for v in shown if v is not None}, reverse=True)
  new: distinct = sorted({v for v in shown if v is not None})
  tests: ['tests/report/test_reporting.py::test_ranks_mark_best_and_second_distinct_values', 'tests/report/test_reporting.py::test_ranks_are_on_the_printed_values_and_ties_share_the_mark',
    'tests/report/test_reporting.py::test_table_cells_are_seed_means_with_std', 'tests/report/test_reporting.py::test_cells_that_print_alike_share_the_mark_and_one_seed_prints_no_std',
    'tests/report/test_reporting.py::test_a_table_says_the_most_seeds_behind_its_cells']
- name: ranks-on-the-unrounded-values
  breaks: 'cells ranked on their unrounded means: cells that print alike get different marks'
  old: shown = [float(printed(v)) if np.isfinite(v) else None for v in values]
  new: shown = [float(v) if np.isfinite(v) else None for v in values]
  tests: ['tests/report/test_reporting.py::test_ranks_mark_best_and_second_distinct_values', 'tests/report/test_reporting.py::test_ranks_are_on_the_printed_values_and_ties_share_the_mark',
    'tests/report/test_reporting.py::test_table_cells_are_seed_means_with_std', 'tests/report/test_reporting.py::test_cells_that_print_alike_share_the_mark_and_one_seed_prints_no_std',
    'tests/report/test_reporting.py::test_a_table_says_the_most_seeds_behind_its_cells']
- name: ranks-a-column-that-prints-alike-is-marked
  breaks: a column whose cells all print alike marks every one of them best
  old: "    if len(distinct) < 2:\n"
  new: "    if len(distinct) < 1:\n"
  tests: ['tests/report/test_reporting.py::test_ranks_mark_best_and_second_distinct_values', 'tests/report/test_reporting.py::test_ranks_are_on_the_printed_values_and_ties_share_the_mark',
    'tests/report/test_reporting.py::test_table_cells_are_seed_means_with_std', 'tests/report/test_reporting.py::test_cells_that_print_alike_share_the_mark_and_one_seed_prints_no_std',
    'tests/report/test_reporting.py::test_a_table_says_the_most_seeds_behind_its_cells']
- name: ranks-every-lower-cell-second
  breaks: every cell below the best is underlined as second best
  old: min(distinct.index(v), 2) for v in shown]
  new: min(distinct.index(v), 1) for v in shown]
  tests: ['tests/report/test_reporting.py::test_ranks_mark_best_and_second_distinct_values', 'tests/report/test_reporting.py::test_ranks_are_on_the_printed_values_and_ties_share_the_mark',
    'tests/report/test_reporting.py::test_table_cells_are_seed_means_with_std', 'tests/report/test_reporting.py::test_cells_that_print_alike_share_the_mark_and_one_seed_prints_no_std',
    'tests/report/test_reporting.py::test_a_table_says_the_most_seeds_behind_its_cells']
- name: tables-say-the-fewest-seeds
  breaks: a table whose cells have different seed counts says the fewest ('one seed' beside a 3-seed mean ± std)
  old: return max(counts, default=1)
  new: return min(counts, default=1)
  tests: ['tests/report/test_reporting.py::test_ranks_mark_best_and_second_distinct_values', 'tests/report/test_reporting.py::test_ranks_are_on_the_printed_values_and_ties_share_the_mark',
    'tests/report/test_reporting.py::test_table_cells_are_seed_means_with_std', 'tests/report/test_reporting.py::test_cells_that_print_alike_share_the_mark_and_one_seed_prints_no_std',
    'tests/report/test_reporting.py::test_a_table_says_the_most_seeds_behind_its_cells', tests/workflow/test_report_captions.py]
lerojd/report/claims.py:
- name: claims-effects-take-bev-rows
  breaks: the BEV rows of the bootstrap overwrite the 3D ones a claim rests on
  old: for r in rows[rows["kind"] == "3d"].to_dict("records")}
  new: for r in rows.to_dict("records")}
  tests: [tests/study/test_claims.py]
- name: claims-row-paper-of-the-first-part
  breaks: a claim's row puts the first part's paper number beside the deciding part's effect
  old: '"expects": r.claim.expects, "paper": (d or r.parts[0]).part.paper,'
  new: '"expects": r.claim.expects, "paper": r.parts[0].part.paper,'
  tests: [tests/study/test_claims.py]
- name: claims-rounded-zero-loses-its-side
  breaks: a CI bound of -0.02 prints as -0.0, as if it touched 0
  old: return f"{value:+.2f}" if value != 0 and text in ("+0.0", "-0.0") else text
  new: return text
  tests: [tests/study/test_claims.py]
lerojd/report/fig_frame.py:
- name: frame-figure-mirrored
  breaks: the BEV shows the sensor's left on the right
  old: 'ax.set_xlim(y_max, y_min)  # y points left'
  new: 'ax.set_xlim(y_min, y_max)  # y points left'
  tests: [tests/report/test_bev_figures.py]
- name: frame-figure-names-unchecked
  breaks: boxes and names of different lengths are not named as such
  old: "    if len(names) != len(boxes):\n        raise ValueError(f\"{len(boxes)} boxes but {len(names)} names\")\n"
  new: ''
  tests: ['tests/data/test_synth.py::test_render_frame_writes_png_and_pdf']
- name: frame-figure-without-the-pdf
  breaks: the PDF asked for is never written
  old: '**view), out_png, out_pdf, tight=True)'
  new: '**view), out_png, None, tight=True)'
  tests: ['tests/data/test_synth.py::test_render_frame_writes_png_and_pdf']
lerojd/report/fig_mstm.py:
- name: curve-fraction-1-of-the-method
  breaks: the MSTM curve's fraction-1 point looks for an mstm-*-f1 run, which does not exist
  old: '        return f"sstm-{modality}-f1"'
  new: '        return f"{method}-{modality}-f1"'
  tests: [tests/report/test_fig_mstm.py]
- name: curves-of-val
  breaks: Fig. 3 plots the val mAP
  old: sel = metrics[(metrics["split"] == "test") & (metrics["kind"] == "3d") & (metrics["class"] == "mAP")
  new: sel = metrics[(metrics["split"] == "val") & (metrics["kind"] == "3d") & (metrics["class"] == "mAP")
  tests: [tests/report/test_fig_mstm.py]
- name: differences-star-when-the-interval-holds-0
  breaks: no difference is ever starred
  old: "r[\"ci_low\"] > 0 or r[\"ci_high\"] < 0)\n"
  new: "r[\"ci_low\"] > 0 and r[\"ci_high\"] < 0)\n"
  tests: [tests/report/test_fig_mstm.py]
lerojd/report/fig_qualitative.py:
- name: qualitative-figure-mirrored
  breaks: the qualitative panels show the sensor's left on the right
  old: "            ax.set_xlim(y_max, y_min)\n"
  new: "            ax.set_xlim(y_min, y_max)\n"
  tests: [tests/report/test_bev_figures.py]
- name: qualitative-radar-x-across
  breaks: radar points drawn with x across and y up
  old: ax.scatter(radar[:, 1], radar[:, 0], s=2.0
  new: ax.scatter(radar[:, 0], radar[:, 1], s=2.0
  tests: [tests/report/test_bev_figures.py]
- name: qualitative-gt-in-detection-blue
  breaks: every ground-truth box drawn in the cars' blue, whatever its class
  old: "[CLASS_COLOURS.get(n, OTHER_COLOUR)\n                                                                 for n in panel[\"\
    gt_names\"]]"
  new: "[CLASS_COLOURS[\"Car\"]\n                                                                 for n in panel[\"gt_names\"\
    ]]"
  tests: [tests/report/test_bev_figures.py]
lerojd/report/fig_thinout.py:
- name: fig-thinout-index-past-the-cloud
  breaks: an index equal to the cloud size passes the check
  old: 'if index.size and (index.min() < 0 or index.max() >= n):'
  new: 'if index.size and (index.min() < 0 or index.max() > n):'
  tests: [tests/report/test_fig_thinout.py, tests/report/test_units.py]
- name: fig-thinout-float-indices
  breaks: float kept-index arrays are accepted
  old: 'if index.ndim != 1 or (index.size and not np.issubdtype(index.dtype, np.integer)):'
  new: 'if index.ndim != 1:'
  tests: [tests/report/test_fig_thinout.py]
- name: fig-thinout-strategy-unchecked
  breaks: an unknown strategy's cell is drawn
  old: 'if strategy not in STRATEGIES:'
  new: 'if not strategy:'
  tests: [tests/report/test_fig_thinout.py]
lerojd/report/figures.py:
- name: figure-without-the-pdf
  breaks: save_figure never writes the PDF asked for
  old: tmp_pdf = stack.enter_context(atomic_path(out_pdf)) if out_pdf is not None else None
  new: tmp_pdf = None
  tests: [tests/report/test_figures.py, 'tests/data/test_synth.py::test_render_frame_writes_png_and_pdf']
- name: chosen-frame-of-the-last-test-frame
  breaks: without --frame, the example figures show the last test frame, not the first
  old: "    return frames[0]\n"
  new: "    return frames[-1]\n"
  tests: [tests/report/test_figures.py]
- name: dataset-name-drops-seed-0
  breaks: a mini-VoD generated with seed 0 is titled without its seed
  old: f" (seed {seed})" if seed is not None else ""
  new: f" (seed {seed})" if seed else ""
  tests: [tests/report/test_figures.py]
- name: legend-never-in-one-row
  breaks: a legend that fits in one row is broken into two
  old: 'for ncol in range(len(labels), 0, -1):'
  new: 'for ncol in range(len(labels) - 1, 0, -1):'
  tests: [tests/report/test_figures.py]
- name: title-wider-than-the-figure-kept
  breaks: a title up to twice the figure's width is not broken (cut at both sides)
  old: 'if extent.width <= fig.bbox.width * 0.98 or width <= 20:'
  new: 'if extent.width <= fig.bbox.width * 1.98 or width <= 20:'
  tests: [tests/report/test_figures.py]
lerojd/report/html.py:
- name: html-rule-one-row-late
  breaks: the rule between groups of rows is drawn one row below the group's first row
  old: css = ' class="break"' if i in table.breaks and i > 0 else
  new: css = ' class="break"' if i - 1 in table.breaks and i > 0 else
  tests: [tests/report/test_html.py, 'tests/report/test_reporting.py::test_table_cells_are_seed_means_with_std']
- name: html-unnamed-group-spans-one-column
  breaks: 'an unnamed header group (over the row labels) spans one column: every named group sits too far left'
  old: else f'<th colspan="{span}"></th>'
  new: else '<th></th>'
  tests: [tests/report/test_html.py, 'tests/report/test_reporting.py::test_table_cells_are_seed_means_with_std']
- name: html-title-tag-keeps-markup
  breaks: the page's <title> (the browser tab) shows the title's <sup>/<sub> tags as text
  old: f"<title>{re.sub('<[^>]+>', '', table.title)}</title>
  new: f"<title>{table.title}</title>
  tests: [tests/report/test_html.py, 'tests/report/test_reporting.py::test_table_cells_are_seed_means_with_std']
- name: html-code-unescaped
  breaks: an id with <, > or & is written into the page unescaped
  old: return f"<code>{escape(text)}</code>"
  new: return f"<code>{text}</code>"
  tests: [tests/report/test_html.py, 'tests/report/test_reporting.py::test_table_cells_are_seed_means_with_std']
lerojd/report/paper.py:
- name: paper-table-columns-shifted
  breaks: the paper's numbers are read one column to the left
  old: 'return {exp: dict(zip(columns, values, strict=True)) for exp, values in rows.items()}'
  new: 'return {exp: dict(zip(columns[1:] + columns[:1], values, strict=True)) for exp, values in rows.items()}'
  tests: [tests/report/test_reporting.py, tests/report/test_paper_numbers.py]
- name: paper-detector-tables-of-every-table
  breaks: every paper table counts as a detector's own table
  old: if "detector" in block}
  new: '}'
  tests: [tests/report/test_reporting.py]
- name: paper-label-of-the-caption
  breaks: a table's source label is its caption
  old: return paper_numbers()["tables"].get(name, {}).get("label")
  new: return paper_numbers()["tables"].get(name, {}).get("caption")
  tests: [tests/report/test_reporting.py, tests/report/test_paper_numbers.py]
lerojd/report/table_kd.py:
- name: kd-table-references-fill-every-column
  breaks: reference rows fill every variant's column with their own run
  old: return row if variant == "init" else None
  new: return row
  tests: [tests/report/test_reporting.py]
- name: kd-table-ranks-the-references
  breaks: reference rows take part in the column ranking
  old: "means = [cells[(t, variant, region)][0] for t in spec.teachers]\n            rank.update({(t, variant, region):\
    \ r for t, r in zip(spec.teachers,"
  new: "means = [cells[(t, variant, region)][0] for t in spec.rows]\n            rank.update({(t, variant, region): r for\
    \ t, r in zip(spec.rows,"
  tests: [tests/report/test_reporting.py]
- name: kd-table-teacher-best-of-the-column
  breaks: each teacher's best variant marked from the Init column of all teachers
  old: means = [cells[(teacher, v, region)][0] for v in spec.variants]
  new: means = [cells[(t, spec.variants[0], region)][0] for t in spec.teachers]
  tests: [tests/report/test_reporting.py]
lerojd/report/tables.py:
- name: table-cells-of-bev-ap
  breaks: table cells hold BEV AP instead of 3D AP
  old: sel = metrics[(metrics["split"] == "test") & (metrics["kind"] == "3d") & (metrics["detector"] == detector)
  new: sel = metrics[(metrics["split"] == "test") & (metrics["kind"] == "bev") & (metrics["detector"] == detector)
  tests: [tests/report/test_reporting.py]
- name: table-std-of-the-population
  breaks: the std over seeds divides by n, not n - 1
  old: '"std": grouped.std(ddof=1)'
  new: '"std": grouped.std(ddof=0)'
  tests: [tests/report/test_reporting.py]
- name: table-deltas-of-the-bev
  breaks: Table 2's differences are taken from the BEV bootstrap
  old: sel = bootstrap[(bootstrap["baseline"] == table.baseline) & (bootstrap["kind"] == "3d")
  new: sel = bootstrap[(bootstrap["baseline"] == table.baseline) & (bootstrap["kind"] == "bev")
  tests: [tests/report/test_reporting.py]
- name: latex-rule-one-row-late
  breaks: 'structure: the .tex rule between groups is drawn one row late'
  old: 'if i in table.group_breaks and i > 0:'
  new: 'if i - 1 in table.group_breaks and i > 1:'
  tests: [tests/report/test_structure.py]
- name: table2-groups-swapped
  breaks: 'structure: Table 2 lists the RL chains before the L chains'
  old: rows = ["sstm-R"] + [e["id"] for e in lidar + mixed]
  new: rows = ["sstm-R"] + [e["id"] for e in mixed + lidar]
  tests: [tests/report/test_structure.py]
lerojd/report/titles.py:
- name: titles-companion-not-named
  breaks: a table and its _vs_paper companion get the same title
  old: return f"{title}, beside the paper" if name != base else title
  new: return title
  tests: [tests/study/test_grid.py]
- name: titles-lidar-sstm-caption-per-strategy
  breaks: the lidar-SSTM tables ask for a caption file per strategy, which does not exist
  old: return "tableS_lidar_sstm" if name.startswith("tableS_lidar_sstm_") else name
  new: return name
  tests: [tests/study/test_grid.py]
- name: titles-unknown-table-without-name
  breaks: a table without a title is listed blank
  old: title = TITLES.get(base, base)
  new: title = TITLES.get(base, "")
  tests: [tests/study/test_grid.py]
