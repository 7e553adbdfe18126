"""Every bad option value of every command: exit 2, one error line, no traceback."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

from drake_holegrasp.cli import main

CASES = [
    ["loops", "torus", "--max-edge", "0"],
    ["loops", "torus", "--max-edge", "-1"],
    ["loops", "torus", "--max-edge", "nan"],
    ["loops", "torus", "--max-edge", "1e-9"],  # a complex with no edges
    ["loops", "torus", "--points", "0"],
    ["loops", "torus", "--points", "-5"],
    ["loops", "torus", "--points", "3"],
    ["loops", "torus", "--noise", "-1"],
    ["loops", "torus", "--noise", "1e6"],
    ["loops", "torus", "--min-persistence", "0.5"],
    ["loops", "torus", "--scale", "0"],
    ["loops", "torus", "--scale", "-2"],
    ["loops", "torus", "--units", "furlong"],
    ["loops", "torus", "--voxel", "0"],
    ["loops", "torus", "--max-points", "0"],
    ["loops", "no_such_object_or_file"],
    ["loops", "{strings}"],
    ["loops", "{cloud}", "--json", "{cloud}"],
    ["grasp", "torus", "--loop", "99"],
    ["grasp", "torus", "--segment", "999"],
    ["grasp", "torus", "--controller", "nope"],
    ["grasp", "torus", "--max-time", "0"],
    ["grasp", "torus", "--max-time", "1e-9"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--max-time", "1e-9"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--workers", "0"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--record-best", "-1"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--max-hypotheses", "0"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--force-closure-budget", "0"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--force-closure-budget", "1.5"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--search-budget", "0"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--search-budget", "9"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--hypothesis-timeout", "0"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--hypothesis-timeout", "5", "--workers", "1"],
    ["batch", "{tmp}/nothing/*.obj", "--out", "{tmp}/b"],
    ["experiment", "no-such-experiment", "--out", "{tmp}/e"],
    # a flag the experiment would ignore is refused, not dropped
    ["experiment", "baselines", "--controller", "paper", "--out", "{tmp}/e"],
    ["experiment", "controller-ablation", "--controller", "paper", "--out", "{tmp}/e"],
    ["experiment", "benchmark", "--cage", "--out", "{tmp}/e"],
    ["experiment", "cup-scale", "--objects", "hoop_mw", "--out", "{tmp}/e"],
    ["experiment", "five-objects", "--executor", "dask", "--out", "{tmp}/e"],
    ["experiment", "baselines", "--approach-fallback", "--out", "{tmp}/e"],
    ["experiment", "baselines", "--methods", "ours", "squeeze", "--out", "{tmp}/e"],
    ["experiment", "five-objects", "--methods", "ours", "--out", "{tmp}/e"],
    ["experiment", "baselines", "--finish", "controller", "--out", "{tmp}/e"],
    ["experiment", "five-objects", "--finish", "squeeze", "--out", "{tmp}/e"],
    ["hypotheses", "torus", "--out", "{tmp}/h", "--no-score"],  # best-of needs the score
    ["hypotheses", "torus", "--out", "{tmp}/h", "--finish", "squeeze"],
    # outputs: never a folder, FIFO or device, never one path for two outputs, never ''
    ["loops", "torus", "--json", "{tmp}"],
    ["loops", "torus", "--json", "{fifo}"],
    ["loops", "torus", "--json", "/dev/null"],
    ["loops", "torus", "--json", "{tmp}/same", "--html", "{tmp}/same"],
    ["grasp", "torus", "--json", "{tmp}/g.png", "--plot", "{tmp}/g.png"],
    ["grasp", "torus", "--plot", "{tmp}/out.txt"],  # refused before simulating
    ["loops", "torus", "--json", ""],
    ["hypotheses", "torus", "--out", ""],
    ["hypotheses", "torus", "--out", "{cloud}"],
    # inputs with limits (issue 41)
    ["loops", "{complex}"],  # complex numbers are not coordinates
    ["loops", "{cycle}"],  # an .sdf that includes itself (Drake would crash)
    ["loops", "{cycle}", "--package-path", "/"],  # not a crawl of the whole disk
    ["loops", "torus", "--scale", "1e308"],
    ["loops", "{cloud}", "--scale", "1e308"],
    ["loops", "torus", "--scale", "1e-6"],
    ["loops", "torus", "--points", "160000"],
    ["loops", "torus", "--points-cap", "200000"],  # over the cloud limit: says the largest
    ["loops", "torus", "--points-cap", "0"],
    ["loops", "{big}", "--units", "m"],  # over the cloud limit: names --max-points
    ["batch", "{tmp}/missing.obj", "--out", "{tmp}/b"],
    ["batch", "{complex}", "--out", "{tmp}/b"],  # nothing could be run
    ["grasp", "cup", "--table", "0.05"],  # above the cup's base: it would cut the cup
    ["grasp", "cup", "--table", "nan"],
    ["hypotheses", "cup", "--out", "{tmp}/h", "--table", "0.05"],
]


def _run(argv) -> int:
    try:
        return main(argv)
    except SystemExit as exc:  # argparse's own refusals
        return exc.code


@pytest.mark.parametrize("case", CASES, ids=[" ".join(c[:4]) for c in CASES])
def test_bad_value_exits_2_with_one_line(case, tmp_path, capsys):
    cloud = tmp_path / "cloud.npy"
    np.save(cloud, np.random.default_rng(0).normal(size=(200, 3)))
    strings = tmp_path / "strings.npy"
    np.save(strings, np.array(["a", "b", "c"]))
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    complex_cloud = tmp_path / "complex.npy"
    np.save(complex_cloud, np.random.default_rng(0).normal(size=(200, 3)) * (1 + 1j))
    big = tmp_path / "big.npy"
    np.save(big, np.random.default_rng(0).uniform(0, 0.2, size=(160_000, 3)))
    cycle = tmp_path / "cycle.sdf"
    cycle.write_text(f"<sdf version='1.9'><model name='m'><include><uri>file://{cycle}</uri>"
                     "</include></model></sdf>")
    argv = [a.format(tmp=tmp_path, cloud=cloud, strings=strings, fifo=fifo,
                     complex=complex_cloud, big=big, cycle=cycle) for a in case]
    assert _run(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    errors = [line for line in err.splitlines() if "error:" in line]
    assert len(errors) == 1, err


def test_an_internal_error_is_one_line_and_the_traceback_is_there_on_ask(monkeypatch, capsys):
    from drake_holegrasp import cli

    def broken(args):
        raise ZeroDivisionError("division by zero\nmore detail")

    monkeypatch.setattr(cli.commands, "cmd_loops", broken)
    monkeypatch.delenv("HOLEGRASP_DEBUG", raising=False)
    assert _run(["loops", "torus"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "internal error: ZeroDivisionError" in err
    monkeypatch.setenv("HOLEGRASP_DEBUG", "1")
    with pytest.raises(ZeroDivisionError):
        main(["loops", "torus"])


def test_an_unknown_method_lists_the_methods(tmp_path, capsys):
    from drake_holegrasp.experiments.methods import METHODS

    assert _run(["experiment", "baselines", "--methods", "squeeze", "--out",
                 str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert all(name in err for name in METHODS)


def test_an_output_never_replaces_a_fifo_or_a_device(tmp_path):
    """The atomic replace would swap a FIFO or device node for a regular file (as root,
    /dev/null itself): the library refuses the path and leaves what is there."""
    from drake_holegrasp.errors import OutputFileError
    from drake_holegrasp.objects.cache import write_atomically

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for path in (fifo, tmp_path, "/dev/null"):
        with pytest.raises(OutputFileError, match="not a file"):
            write_atomically(path, "x")
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert write_atomically(tmp_path / "plain.json", "{}").read_text() == "{}"
