"""Write docs/api/*.rst, the API reference's pages: one per layer of the package, every module
of it by autodoc. Run after adding, moving or renaming a module (tests/test_docs.py checks the
pages list every module).

    python tools/api_pages.py
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "drake_holegrasp"
API = ROOT / "docs" / "api"

#: The layers, from the bottom up, and their titles.
LAYERS = (
    ("topology", "Topology: complexes, exact loops, winding and linking (no Drake)"),
    ("objects", "Objects: built-in stand-ins, third-party meshes, inputs, the caging set"),
    ("grasping", "Grasping maths: frames, start poses, planning, the task map, distances "
                 "(no Drake)"),
    ("hand", "The Barrett BH8-280: facts, layout, plant, planning"),
    ("config", "Settings: the grasp run's groups, naming and overriding them, config files"),
    ("systems", "Drake LeafSystems"),
    ("viz", "Meshcat drawing and HTML recordings"),
    ("diagrams", "Diagrams: the plant scene, the grasp chain, one run, the depth camera"),
    ("evaluation", "Evaluation: the physics protocols, the grasp tester, results, ranking"),
    ("runs", "Runs: the store, run folders, executors"),
    ("reports", "Reports: summaries, plots, statistics, index pages"),
    ("procedure1", "Procedure 1: settings, plan, worker, the run of an object, batches"),
    ("experiments", "Experiments: the paper's, the baselines, the caging benchmark"),
    ("cli", "The holegrasp command"),
)
#: Top-level modules, on their own page.
TOP = ("errors", "provenance", "launch")
#: Modules that only re-export another's names (documented there).
RE_EXPORTS = {"drake_holegrasp.topology.errors": "drake_holegrasp.errors"}


def _section(full: str) -> list[str]:
    lines = [f"``{full}``", "-" * (len(full) + 4), "", f".. automodule:: {full}"]
    if full in RE_EXPORTS:
        lines += ["   :no-members:", "", f"   Its names are :mod:`{RE_EXPORTS[full]}`'s."]
    return lines + [""]


def layer_modules(layer: str) -> list[str]:
    """The modules of one layer (a subpackage), by name."""
    return sorted(f"drake_holegrasp.{layer}.{p.stem}" for p in (PACKAGE / layer).glob("*.py")
                  if p.stem not in ("__init__", "__main__"))


def pages() -> dict[str, str]:
    """{file name: text} of every API page."""
    out = {}
    for layer, title in LAYERS:
        lines = [title, "=" * len(title), "", f".. automodule:: drake_holegrasp.{layer}",
                 "   :no-members:", ""]
        for full in layer_modules(layer):
            lines += _section(full)
        out[f"{layer}.rst"] = "\n".join(lines)
    title = "Errors, provenance, the console script"
    lines = [title, "=" * len(title), ""]
    for name in TOP:
        lines += _section(f"drake_holegrasp.{name}")
    out["settings.rst"] = "\n".join(lines)
    index = ["API reference", "=============", "",
             "The package's layers, from the bottom up; each imports only from the ones before "
             "it.", "", ".. toctree::", "   :maxdepth: 1", "", "   settings"]
    index += [f"   {layer}" for layer, _ in LAYERS]
    out["index.rst"] = "\n".join(index) + "\n"
    return out


def main() -> None:
    API.mkdir(parents=True, exist_ok=True)
    for name, text in pages().items():
        (API / name).write_text(text)
    print(f"wrote {len(pages())} pages in {API}")


if __name__ == "__main__":
    main()
