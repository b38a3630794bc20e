"""The study's dataset ids (one parser, `parse_dataset`, and its inverse, `dataset_id`) and the paper's notation for
an experiment (its Table 1): T^{TM}_{LS / TO} -> T, from the stage chain. Torch-free: the workflow plans with it.

A chain is the list of dataset ids its stages train on, first to last: `R`, `L-f1`, `RL-f1`,
`L-<strategy>-f<D>`, `RL-<strategy>-f<D>` (lidar thinned to 1/D). Examples (paper Table 1):
['RL-f1'] -> RL^SSTM_1; ['L-f1', 'L-voxel-f2', 'L-voxel-f4'] -> L^MSTM_{1-1/4/vox};
['RL-f1', ..., 'RL-voxel-f16', 'R'] -> RL^MSTM_{1-1/16/vox} -> R;
['L-f1', ..., 'L-voxel-f8', 'RL-voxel-f16', 'R'] -> L^MSTM_{1-1/16/vox} -> R (the paper counts the
RL_{1/16} step in the lidar range).
A KD student (method = its variant) is its teacher's name, then `-> R^<KD>` (paper Sec. 4, Tables 4 and S):
['RL-voxel-f4', 'R'], "feature" -> RL^SSTM_{1/4 / vox} -> R^feat; the Init-only student has no superscript.
"""

from __future__ import annotations

from typing import NamedTuple

SHORT = {"random": "rand", "knn": "knn", "voxel": "vox"}  # the paper's thin-out abbreviations
KD_SHORT = {"init": "", "logit": "log", "feature": "feat", "label": "lab", "joint": "joint"}  # the paper's KD names


class Dataset(NamedTuple):  # a tuple, so that the workflow unpacks it: modality, strategy, den = parse_dataset(d)
    modality: str  # "L", "RL" or "R"
    strategy: str | None  # None for R and the full cloud
    den: int  # lidar fraction 1/den (1 for R and the full cloud)


def parse_dataset(dataset: str) -> Dataset:
    """'RL-voxel-f4' -> Dataset('RL', 'voxel', 4); 'L-f1' -> ('L', None, 1); 'R' -> ('R', None, 1)."""
    parts = dataset.split("-")
    if parts == ["R"]:
        return Dataset("R", None, 1)
    if len(parts) == 2 and parts[0] in ("L", "RL") and parts[1] == "f1":
        return Dataset(parts[0], None, 1)
    if len(parts) == 3 and parts[0] in ("L", "RL") and parts[2].startswith("f") and parts[2][1:].isdigit():
        return Dataset(parts[0], parts[1], int(parts[2][1:]))
    raise ValueError(f"not a dataset id: {dataset!r} (R, L-f1, RL-f1, L-<strategy>-f<D>, RL-<strategy>-f<D>)")


def dataset_id(modality: str, strategy: str | None, den: int) -> str:
    """The inverse of parse_dataset: ('RL', 'voxel', 4) -> 'RL-voxel-f4'; ('L', _, 1) -> 'L-f1'; ('R', _, _) -> 'R'."""
    if modality == "R":
        return "R"
    return f"{modality}-f1" if den == 1 else f"{modality}-{strategy}-f{den}"


def experiment_chain(experiment: str) -> tuple[list[str], str]:
    """(stage chain, method) of an experiment id, the inverse of the study's grid (lerojd.study.grid):
    'sstm-RL-voxel-f4' -> (['RL-voxel-f4'], 'sstm'); 'mstm-L-voxel-f4' -> (['L-f1', 'L-voxel-f2', 'L-voxel-f4'],
    'mstm'); '...-RL-f16' and '-R' add a stage on another modality (the strategy stays the chain's);
    'kd-RL-f1-logit' -> (['RL-f1', 'R'], 'logit'). ValueError for anything else."""
    tokens = experiment.split("-")
    head, rest = tokens[0], tokens[1:]

    def take_dataset() -> str:
        if rest[:1] == ["R"]:
            return rest.pop(0)
        if len(rest) >= 2 and rest[0] in ("L", "RL") and rest[1] == "f1":
            return f"{rest.pop(0)}-{rest.pop(0)}"
        if len(rest) >= 3 and rest[0] in ("L", "RL") and rest[2][:1] == "f" and rest[2][1:].isdigit():
            return f"{rest.pop(0)}-{rest.pop(0)}-{rest.pop(0)}"
        raise ValueError(f"not an experiment id: {experiment!r} (no dataset where one is due)")

    if head not in ("sstm", "mstm", "kd") or not rest:
        raise ValueError(f"not an experiment id: {experiment!r} (sstm-, mstm- or kd-<dataset>...)")
    first = parse_dataset(take_dataset())
    if head == "kd":
        if len(rest) != 1 or rest[0] not in KD_SHORT:
            raise ValueError(f"not an experiment id: {experiment!r} (kd-<teacher dataset>-<{'|'.join(KD_SHORT)}>)")
        return [dataset_id(*first), "R"], rest[0]
    if head == "mstm":  # the chain through every halving up to the named fraction
        chain = [dataset_id(first.modality, first.strategy, 2**k) for k in range(first.den.bit_length())]
    else:
        chain = [dataset_id(*first)]
    while rest:
        if rest[0] == "R":
            chain.append(rest.pop(0))
        elif len(rest) >= 2 and rest[0] in ("L", "RL") and rest[1][:1] == "f" and rest[1][1:].isdigit():
            modality, den = rest.pop(0), int(rest.pop(0)[1:])
            chain.append(dataset_id(modality, first.strategy, den))
        else:
            raise ValueError(f"not an experiment id: {experiment!r} (a step is -R or -<L|RL>-f<D>)")
    return chain, "mstm" if head == "mstm" or len(chain) > 1 else head


def _fraction(den: int, style: str) -> str:
    if den == 1:
        return "1"
    return rf"\sfrac{{1}}{{{den}}}" if style == "tex" else f"1/{den}"


def _mathrm(text: str) -> str:
    """Upright text in matplotlib's mathtext (spaces kept: math mode drops them)."""
    return r"\mathrm{" + text.replace(" ", r"\ ") + "}"


def notation(chain: list[str], method: str, style: str = "text") -> str:
    """The paper's name of the experiment whose stages train on `chain` (style "text"; "md", HTML sub- and
    superscripts; "tex"; or "mathtext", matplotlib's, for figure titles)."""
    if method in KD_SHORT:
        return _kd_notation(chain, method, style)
    stages = [parse_dataset(d) for d in chain]
    first, last = stages[0], stages[-1]
    strategy = next((s.strategy for s in stages if s.strategy), None)
    same = [s for s in stages if s.modality == first.modality]
    if last.modality == "R" and first.modality != "R":
        lidar_dens = [s.den for s in stages if s.modality != "R"]
    else:
        lidar_dens = [s.den for s in same]
    top = method.upper()
    if first.modality == "R":
        share = ""
    elif method == "mstm":
        share = f"1-{_fraction(max(lidar_dens), style)}"
    else:
        share = _fraction(first.den, style)
    if share and strategy and max(lidar_dens) > 1:
        share += f" / {SHORT.get(strategy, strategy)}"
    tail = ""
    if last.modality != first.modality:
        tail = last.modality if last.modality == "R" else f"{last.modality}_{_fraction(last.den, 'text')}"
    if style == "tex":
        head = rf"$\text{{{first.modality}}}^{{\text{{{top}}}}}" + (rf"_{{\text{{{share}}}}}" if share else "")
        if tail and last.modality != "R":
            tail = rf"{last.modality}}}_{{\text{{{_fraction(last.den, 'tex')}}}"
        return head + (rf"\rightarrow\text{{{tail}}}$" if tail else "$")
    step = _fraction(last.den, "text")  # a last step onto RL at a fraction (the paper's -> RL_1/16)
    if style == "md":
        head = f"{first.modality}<sup>{top}</sup>" + (f"<sub>{share}</sub>" if share else "")
        if tail and last.modality != "R":
            tail = f"{last.modality}<sub>{step}</sub>"
        return head + (f" → {tail}" if tail else "")
    if style == "mathtext":
        # the range 1-1/D with an en dash: mathtext sets a hyphen as a spaced minus sign
        head = f"{first.modality}$^{{{_mathrm(top)}}}" + (f"_{{{_mathrm(share.replace('-', '–'))}}}" if share else "")
        head += "$"
        if tail and last.modality != "R":
            tail = f"{last.modality}$_{{{_mathrm(step)}}}$"
        return head + (f" → {tail}" if tail else "")
    head = f"{first.modality}^{top}" + (f"_{{{share}}}" if share else "")
    return head + (f" -> {tail}" if tail else "")


def _kd_notation(chain: list[str], variant: str, style: str) -> str:
    """A student of the SSTM teacher trained on chain[0], distilled on radar (chain[1]) with `variant`."""
    if len(chain) != 2 or parse_dataset(chain[1]).modality != "R":
        raise ValueError(f"a KD student's chain is [teacher dataset, 'R'], got {chain!r}")
    teacher, kd = notation(chain[:1], "sstm", style), KD_SHORT[variant]
    if style == "tex":
        return teacher[:-1] + r"\rightarrow\text{R}" + (rf"^{{\text{{{kd}}}}}$" if kd else "$")
    if style == "md":
        return teacher + " → R" + (f"<sup>{kd}</sup>" if kd else "")
    if style == "mathtext":
        return teacher + " → R" + (f"$^{{{_mathrm(kd)}}}$" if kd else "")
    return teacher + " -> R" + (f"^{kd}" if kd else "")
