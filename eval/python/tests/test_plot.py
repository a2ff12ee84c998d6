"""Figures are written, non-empty and not blank; the LaTeX rows hold the CLI's numbers."""
import os
import subprocess
import sys

import numpy as np
import pytest

import rio10
import rio10.plot
from conftest import read_json


@pytest.fixture(scope="session")
def two_methods(world, stats, predicted, cli_eval, work):
    """The CLI's summary and a second, noisier method evaluated in Python."""
    frames, matrices = predicted[:2]
    noisy = matrices.copy()
    noisy[:, :3, 3] += 0.2
    second = rio10.evaluate(noisy, frames=frames, data=world, stats=stats,
                            convention="camera-to-world")
    return {"cli": read_json(cli_eval / "summary.json"), "shifted": second}


def assert_image(path, min_px=200):
    from matplotlib import image
    assert path.exists() and path.stat().st_size > 1000, path
    if path.suffix == ".png":
        pixels = image.imread(path)
        assert pixels.shape[0] >= min_px and pixels.shape[1] >= min_px, pixels.shape
        assert float(np.std(pixels[..., :3])) > 0.01, "blank image"
    elif path.suffix == ".pdf":
        assert path.read_bytes().startswith(b"%PDF")
    elif path.suffix == ".svg":
        text = path.read_text()
        assert "<svg" in text and text.count("<path") > 10


@pytest.mark.parametrize("fmt", ["png", "pdf", "svg"])
def test_every_figure_is_written(two_methods, work, fmt):
    out = work / f"figures_{fmt}"
    written = rio10.plot.write_figures(two_methods, out, fmt=fmt)
    names = sorted(p.name for p in written)
    assert names == sorted([f"curves.{fmt}", f"correlation.{fmt}", f"filters.{fmt}",
                            f"sequences.{fmt}", "table.tex"])
    for path in written:
        if path.suffix != ".tex":
            assert_image(path)


def test_curves_use_the_thesis_axis_ranges_and_one_colour_per_method(two_methods):
    import matplotlib.colors
    import matplotlib.pyplot as plt
    figure = rio10.plot.cumulative_curves(two_methods)
    axes = figure.axes
    assert [axis.get_xlim() for axis in axes] == [(0, 0.25), (0, 0.5), (0, 20)]
    assert all(axis.get_ylim() == (0, 1) for axis in axes)
    for axis in axes:
        colours = [matplotlib.colors.to_hex(line.get_color()) for line in axis.get_lines()]
        assert colours == [rio10.plot.PALETTE[0].lower(), rio10.plot.PALETTE[1].lower()]
    bars = rio10.plot.filter_bars(two_methods)
    assert matplotlib.colors.to_hex(bars.axes[0].patches[0].get_facecolor()) == \
        rio10.plot.PALETTE[0].lower()
    plt.close("all")


def test_curve_pixels_differ_between_methods(two_methods, work):
    from matplotlib import image
    one = work / "one.png"
    both = work / "both.png"
    rio10.plot.cumulative_curves({"cli": two_methods["cli"]}, one)
    rio10.plot.cumulative_curves(two_methods, both)
    a, b = image.imread(one), image.imread(both)
    assert a.shape == b.shape and not np.array_equal(a, b)


def test_latex_row_holds_the_cli_numbers(cli_eval):
    summary = read_json(cli_eval / "summary.json")
    m = summary["metrics"]
    row = rio10.latex_row(summary, "My_method & co")
    cells = [c.strip() for c in row.removesuffix(r"\\").split("&")]
    expected = [f"{m['e_a_0.05m_5deg']:.4f}", f"({m['median_dt_m']:.2f}, {m['median_dr_deg']:.2f})",
                f"{m['e_f_0.05']:.4f}", f"{m['e_f_0.15']:.4f}", f"{m['na']:.4f}",
                f"{m['outlier_a_0.5m_25deg']:.4f}", f"{m['outlier_f_0.5']:.4f}"]
    assert cells[-7:] == expected
    assert row.startswith(r"My\_method \& co & ")


def test_latex_table_is_booktabs_in_thesis_order(two_methods):
    table = rio10.latex_table(two_methods)
    lines = table.splitlines()
    assert lines[1] == r"\toprule" and lines[3] == r"\midrule" and lines[-2] == r"\bottomrule"
    assert lines[2] == ("Method & Pose(0.05 m, 5 deg) & median (dt, dr) & DCRE(0.05) & "
                        r"DCRE(0.15) & N/A & Outlier(0.5 m, 25 deg) & Outlier(0.5) \\")
    assert lines[4].startswith("cli & ") and lines[5].startswith("shifted & ")


def test_command_line(cli_eval, work):
    out = work / "cli_figures"
    env = dict(os.environ, MPLBACKEND="Agg")
    result = subprocess.run([sys.executable, "-m", "rio10.plot", str(cli_eval / "summary.json"),
                             "--name", "baseline", "--out", str(out), "--format", "png"],
                            capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr
    for name in ("curves.png", "correlation.png", "filters.png", "sequences.png"):
        assert_image(out / name)
    assert (out / "table.tex").read_text().count("baseline & ") == 1
    bad = subprocess.run([sys.executable, "-m", "rio10.plot", str(work / "missing.json"),
                          "--out", str(out)], capture_output=True, text=True, env=env)
    assert bad.returncode == 1 and "missing.json" in bad.stderr
