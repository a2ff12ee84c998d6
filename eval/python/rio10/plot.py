"""Paper figures and LaTeX rows from `rio10 eval` summaries (summary.json files or dicts).

    python3 -m rio10.plot out/a/summary.json out/b/summary.json --out figures --format pdf

draws, with the thesis' axis ranges and one colour per method in every figure:
  curves.FMT       cumulative recall of DCRE (0-0.25), translation (0-0.5 m) and rotation
                   (0-20 deg), thesis Fig. 8.4 (the official plot script's figure)
  correlation.FMT  DCRE(0.15) per bin of SemanticChange, GeometricChange, NSSD and NCCOEFF with
                   the running average over 10 bins (dashed), thesis Fig. 8.5 (needs --stats)
  filters.FMT      DCRE(0.15) per challenge filter, thesis Tbl. 8.4 as bars (needs --stats)
  sequences.FMT    DCRE(0.15) per sequence (the per-sequence table of summary.json)
  table.tex        the booktabs rows of thesis Tbl. 8.1
Matplotlib is imported only by the drawing functions: `import rio10` works without it.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
from typing import Iterable, Mapping, Optional, Sequence, Union

Summaries = Mapping[str, dict]

# The thesis' axis ranges (Fig. 8.4): also the x range of summary.json's curves.
CURVE_AXES = (
    ("dcre", "DCRE", (0.0, 0.25)),
    ("dt_m", "translation error [m]", (0.0, 0.5)),
    ("dr_deg", "rotation error [deg]", (0.0, 20.0)),
)
CORRELATION_STATISTICS = ("SemanticChange", "GeometricChange", "NSSD", "NCCOEFF")
# Thesis Tbl. 8.1, in its column order.
TABLE_COLUMNS = ("Pose(0.05 m, 5 deg)", "median (dt, dr)", "DCRE(0.05)", "DCRE(0.15)", "N/A",
                 "Outlier(0.5 m, 25 deg)", "Outlier(0.5)")
# Colour-blind-safe palette (Okabe-Ito); method k of the list given gets colour k everywhere.
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
           "#000000")
FORMATS = ("pdf", "svg", "png")


def method_colours(names: Iterable[str]) -> dict:
    """name -> colour, by position in ``names`` (the same list gives the same colours)."""
    return {name: PALETTE[k % len(PALETTE)] for k, name in enumerate(names)}


def load_summaries(sources: Union[Summaries, Sequence], names: Optional[Sequence[str]] = None
                   ) -> dict:
    """name -> summary dict from summary.json paths (named after their folder, e.g.
    out/pnp/summary.json -> "pnp", unless ``names`` are given), summary dicts, Evaluation
    objects, or a mapping name -> any of these."""
    if isinstance(sources, Mapping):
        items = list(sources.items())
    else:
        sources = list(sources)
        if names is not None and len(names) != len(sources):
            raise ValueError(f"{len(names)} names for {len(sources)} summaries")
        items = [(None if names is None else names[k], s) for k, s in enumerate(sources)]
    loaded = {}
    for k, (name, source) in enumerate(items):
        if isinstance(source, (str, os.PathLike)):
            path = pathlib.Path(source)
            summary = json.loads(path.read_text())
            name = name or (path.parent.name if path.name == "summary.json" else path.stem)
        elif hasattr(source, "summary"):
            summary = source.summary
        else:
            summary = source
        if not isinstance(summary, dict) or "metrics" not in summary:
            raise ValueError(f"summary {name or k}: not a `rio10 eval` summary.json "
                             "(no 'metrics')")
        name = name or pathlib.Path(summary.get("prediction_file", f"method {k + 1}")).stem
        loaded[str(name)] = summary
    return loaded


def _pyplot():
    import matplotlib
    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")  # files only; a notebook's backend is left alone
    import matplotlib.pyplot as plt
    return plt


def _save(figure, out):
    """Writes the figure to ``out`` (format by suffix) and closes it; without ``out`` returns
    the matplotlib Figure (a notebook shows it)."""
    if out is None:
        return figure
    path = pathlib.Path(out)
    suffix = path.suffix.lstrip(".").lower()
    if suffix not in FORMATS:
        raise ValueError(f"{path}: the figure format must be one of {', '.join(FORMATS)}")
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, bbox_inches="tight", dpi=200)
    _pyplot().close(figure)
    return path


def cumulative_curves(summaries, out=None, *, names: Optional[Sequence[str]] = None):
    """Thesis Fig. 8.4: cumulative DCRE, translation and rotation recall of every method."""
    summaries = load_summaries(summaries, names)
    colours = method_colours(summaries)
    plt = _pyplot()
    figure, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for axis, (key, label, x_range) in zip(axes, CURVE_AXES):
        for name, summary in summaries.items():
            curve = summary.get("curves", {}).get(key)
            if curve:
                axis.plot(curve["x"], curve["y"], color=colours[name], label=name, linewidth=1.6)
        axis.set_xlim(*x_range)
        axis.set_ylim(0, 1)
        axis.set_xlabel(label)
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("fraction of frames")
    axes[-1].legend(loc="lower right", fontsize="small")
    return _save(figure, out)


def change_correlation(summaries, out=None, *, names: Optional[Sequence[str]] = None,
                       statistics: Sequence[str] = CORRELATION_STATISTICS):
    """Thesis Fig. 8.5: DCRE(0.15) per bin of each change statistic (dots) and its running
    average over 10 bins (dashed, the official plot script's), per method."""
    summaries = load_summaries(summaries, names)
    colours = method_colours(summaries)
    plt = _pyplot()
    figure, axes = plt.subplots(1, len(statistics), figsize=(4 * len(statistics), 3.6),
                                squeeze=False)
    drawn = False
    for axis, statistic in zip(axes[0], statistics):
        for name, summary in summaries.items():
            for entry in summary.get("change_correlation") or []:
                if entry["statistic"] != statistic:
                    continue
                lo = [b["lo"] for b in entry["bins"]]
                y = [float("nan") if b["e_f_0.15"] is None else b["e_f_0.15"]
                     for b in entry["bins"]]
                running = [float("nan") if v is None else v for v in entry["running_average"]]
                axis.plot(lo, y, ".", color=colours[name], markersize=3, alpha=0.6)
                axis.plot(lo, running, "--", color=colours[name], label=name)
                drawn = True
        axis.set_ylim(0, 1)
        axis.set_xlabel(statistic + (" [mm]" if statistic == "GeometricChange" else ""))
        axis.grid(alpha=0.3)
    if not drawn:
        plt.close(figure)
        raise ValueError("no summary has change_correlation (run `rio10 eval --stats`)")
    axes[0][0].set_ylabel("DCRE(0.15)")
    axes[0][-1].legend(loc="upper right", fontsize="small")
    return _save(figure, out)


def filter_bars(summaries, out=None, *, names: Optional[Sequence[str]] = None):
    """Thesis Tbl. 8.4 as grouped bars: DCRE(0.15) of every method per challenge filter (an
    empty filter has no bar)."""
    import numpy as np
    summaries = load_summaries(summaries, names)
    colours = method_colours(summaries)
    with_filters = {n: s["filters"] for n, s in summaries.items() if s.get("filters")}
    if not with_filters:
        raise ValueError("no summary has filters (run `rio10 eval --stats`)")
    filter_names = [f["name"] for f in next(iter(with_filters.values()))]
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(max(6, 1.1 * len(filter_names)), 3.6))
    width = 0.8 / len(with_filters)
    x = np.arange(len(filter_names))
    for k, (name, rows) in enumerate(with_filters.items()):
        values = [np.nan if r["e_f_0.15"] is None else r["e_f_0.15"] for r in rows]
        axis.bar(x + (k - (len(with_filters) - 1) / 2) * width, values, width,
                 color=colours[name], label=name)
    axis.set_xticks(x, filter_names, rotation=30, ha="right")
    axis.set_ylim(0, 1)
    axis.set_ylabel("DCRE(0.15)")
    axis.grid(axis="y", alpha=0.3)
    axis.legend(fontsize="small")
    return _save(figure, out)


def sequence_bars(summaries, out=None, *, names: Optional[Sequence[str]] = None):
    """DCRE(0.15) per sequence of every method (summary.json ``per_sequence``)."""
    import numpy as np
    summaries = load_summaries(summaries, names)
    colours = method_colours(summaries)
    sequences = sorted({row["sequence"] for s in summaries.values()
                        for row in s.get("per_sequence", [])})
    if not sequences:
        raise ValueError("no summary has per_sequence rows")
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(max(6, 0.6 * len(sequences)), 3.6))
    width = 0.8 / len(summaries)
    x = np.arange(len(sequences))
    for k, (name, summary) in enumerate(summaries.items()):
        by_sequence = {r["sequence"]: r.get("metrics") for r in summary.get("per_sequence", [])}
        values = [np.nan if not by_sequence.get(q) else by_sequence[q]["e_f_0.15"]
                  for q in sequences]
        axis.bar(x + (k - (len(summaries) - 1) / 2) * width, values, width, color=colours[name],
                 label=name)
    axis.set_xticks(x, sequences, rotation=45, ha="right")
    axis.set_ylim(0, 1)
    axis.set_ylabel("DCRE(0.15)")
    axis.grid(axis="y", alpha=0.3)
    axis.legend(fontsize="small")
    return _save(figure, out)


_LATEX_ESCAPES = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#",
                  "_": r"\_", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}",
                  "^": r"\textasciicircum{}"}


def _latex_escape(text: str) -> str:
    return "".join(_LATEX_ESCAPES.get(c, c) for c in text)


def latex_row(summary, name: str, *, digits: int = 4) -> str:
    """One booktabs row of thesis Tbl. 8.1: name & Pose(0.05 m, 5 deg) & (median dt, dr) &
    DCRE(0.05) & DCRE(0.15) & N/A & Outlier(0.5 m, 25 deg) & Outlier(0.5) \\\\ (fractions
    with ``digits`` decimals, medians in m and deg with 2; '--' for a withheld median)."""
    if hasattr(summary, "summary"):
        summary = summary.summary
    m = summary["metrics"]

    def fraction(key: str) -> str:
        return f"{m[key]:.{digits}f}"

    def median(key: str) -> str:
        return "--" if m.get(key) is None else f"{m[key]:.2f}"

    cells = [_latex_escape(name), fraction("e_a_0.05m_5deg"),
             f"({median('median_dt_m')}, {median('median_dr_deg')})", fraction("e_f_0.05"),
             fraction("e_f_0.15"), fraction("na"), fraction("outlier_a_0.5m_25deg"),
             fraction("outlier_f_0.5")]
    return " & ".join(cells) + r" \\"


def latex_table(summaries, *, names: Optional[Sequence[str]] = None, digits: int = 4) -> str:
    """A booktabs tabular of thesis Tbl. 8.1 (needs \\usepackage{booktabs}), one row per
    method."""
    summaries = load_summaries(summaries, names)
    header = " & ".join(["Method"] + [_latex_escape(c) for c in TABLE_COLUMNS]) + r" \\"
    rows = [latex_row(s, n, digits=digits) for n, s in summaries.items()]
    return "\n".join([r"\begin{tabular}{l" + "c" * len(TABLE_COLUMNS) + "}", r"\toprule", header,
                      r"\midrule", *rows, r"\bottomrule", r"\end{tabular}"]) + "\n"


FIGURES = {
    "curves": cumulative_curves,
    "correlation": change_correlation,
    "filters": filter_bars,
    "sequences": sequence_bars,
}


def write_figures(summaries, out_dir, *, names: Optional[Sequence[str]] = None,
                  fmt: str = "pdf", figures: Sequence[str] = tuple(FIGURES)) -> list:
    """Every figure of ``figures`` that the summaries can give (correlation and filters need
    `rio10 eval --stats`), and table.tex; returns the paths written."""
    summaries = load_summaries(summaries, names)
    out_dir = pathlib.Path(out_dir)
    written = []
    for figure in figures:
        if figure not in FIGURES:
            raise ValueError(f"unknown figure '{figure}' ({', '.join(FIGURES)})")
        try:
            written.append(FIGURES[figure](summaries, out_dir / f"{figure}.{fmt}"))
        except ValueError as error:
            if figure in ("curves",):
                raise
            print(f"rio10.plot: {figure}: skipped: {error}", file=sys.stderr)
    table = out_dir / "table.tex"
    table.write_text(latex_table(summaries))
    written.append(table)
    return written


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python3 -m rio10.plot",
        description="Draw the thesis figures (Fig. 8.4 curves, Fig. 8.5 change correlation, "
                    "Tbl. 8.4 filter bars, per-sequence bars) and the LaTeX rows of Tbl. 8.1 "
                    "from `rio10 eval` summary.json files, one colour per method.")
    parser.add_argument("summaries", nargs="+", help="summary.json files of `rio10 eval`")
    parser.add_argument("--name", action="append", dest="names",
                        help="method name of each summary, in order (default: its folder name)")
    parser.add_argument("--out", required=True, help="output folder (created)")
    parser.add_argument("--format", default="pdf", choices=FORMATS)
    parser.add_argument("--figures", default=",".join(FIGURES),
                        help="comma-separated subset of: " + ", ".join(FIGURES))
    args = parser.parse_args(argv)
    try:
        written = write_figures(args.summaries, args.out, names=args.names, fmt=args.format,
                                figures=[f for f in args.figures.split(",") if f])
    except (OSError, ValueError) as error:
        print(f"rio10.plot: {error}", file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
