"""One page per run: ``index.html`` beside ``report.md``.

The report (if there is one) rendered, every plot embedded, and per object a table of
its hypotheses: key, outcome, max GLI, cage result, and links to its recording and its
plot over time where they exist. Self-contained apart from the recordings and those plots,
which are linked relatively, so the folder can be zipped and opened anywhere.
"""

from __future__ import annotations

import base64
import csv
import html
import json
import re
from dataclasses import dataclass
from pathlib import Path

from ..evaluation.ranking import ranked
from ..objects.cache import write_atomically
from ..runs.store import read_records

PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }}
th {{ background: #f0f0f0; }}
img {{ max-width: 100%; }}
td.ok {{ color: #176b2c; }} td.bad {{ color: #a11; }}
</style></head><body>
{body}
</body></html>
"""


def write_index(folder: str | Path, title: str | None = None) -> Path:
    """Write ``folder/index.html`` from what the run left there; returns its path."""
    import markdown

    folder = Path(folder)
    parts = []
    report = folder / "report.md"
    if report.exists():
        text = markdown.markdown(report.read_text(), extensions=["tables"])
        parts.append(_embed_images(text, folder))
    else:
        parts.append(f"<h1>{html.escape(title or folder.name)}</h1>")
        made = _provenance_of(folder)
        if made:
            parts.append(markdown.markdown(made))
        parts += [f'<p><img alt="{p.stem}" src="{_data_uri(p)}"></p>'
                  for p in sorted(folder.glob("*.png"))]
    for doc_path in _hypothesis_files(folder):
        parts.append(_hypothesis_table(doc_path, folder))
    page = PAGE.format(title=html.escape(title or folder.name), body="\n".join(parts))
    out = write_atomically(folder / "index.html", page)
    return out


def _provenance_of(folder: Path) -> str | None:
    """The line naming what made a run folder's results, from its hypotheses.json."""
    from ..provenance import provenance_line

    path = folder / "hypotheses.json"
    if not path.exists():
        return None
    prov = json.loads(path.read_text()).get("provenance")
    return provenance_line(prov) if prov else None


def _hypothesis_files(folder: Path) -> list[Path]:
    """Each object folder's hypotheses.json, or its hypotheses.csv where only that is kept
    (committed results)."""
    found = []
    for where in [folder, *sorted(p for p in folder.glob("*") if p.is_dir()),
                  *sorted(p for p in folder.glob("*/*") if p.is_dir())]:
        for name in ("hypotheses.json", "hypotheses.csv"):
            if (where / name).exists():
                found.append(where / name)
                break
    return found


@dataclass(frozen=True)
class _Row:
    """What the index shows of a hypothesis (from its record, or a committed CSV row)."""

    key: str
    accepted: bool
    failed: bool
    reason: str | None
    finish: str | None
    load_g: float | None
    max_linking: float | None
    caged: bool | None

    @classmethod
    def of(cls, r) -> _Row:
        return cls(r.key, r.accepted, r.failed, r.reason, r.finish, r.load_g, r.max_linking,
                   r.caged_without_friction)


def _read_hypotheses(path: Path) -> list[_Row]:
    if path.suffix == ".json":
        return [_Row.of(r) for r in read_records(path)]
    rows = []
    for r in csv.DictReader(path.open()):
        caged, load = r.get("caged_without_friction"), r.get("escape_load_g")
        rows.append(_Row(r["key"], r["accepted"] == "True", r.get("failed") == "True",
                         r.get("reason"), r.get("finish") or None,
                         float(load) if load else None,
                         float(r["max_linking"]) if r["max_linking"] else None,
                         {"True": True, "False": False}.get(caged) if caged else None))
    return rows


def _data_uri(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _embed_images(text: str, folder: Path) -> str:
    def embed(match: re.Match) -> str:
        src = match.group(1)
        path = folder / src
        return f'src="{_data_uri(path)}"' if path.suffix == ".png" and path.exists() else \
            match.group(0)

    return re.sub(r'src="([^"]+)"', embed, text)


def _outcome(h: _Row) -> tuple[str, str]:
    if h.failed:
        return "failed: " + (h.reason or ""), "bad"
    if not h.accepted:
        return "rejected: " + (h.reason or ""), "bad"
    return "simulated", "ok"


def _hand_line(doc_path: Path) -> str:
    """Which hand made the grasps (from the run's settings), as a paragraph."""
    from ..hand.spec import DEFAULT_HAND, HANDS

    try:
        config = json.loads(doc_path.read_text()).get("config") or {}
    except (OSError, ValueError):
        return ""
    name = ((config.get("grasp") or config).get("scene") or {}).get("hand", DEFAULT_HAND)
    title = HANDS[name].title if name in HANDS else name
    return f"<p>Hand: {html.escape(title)} (<code>--hand {html.escape(name)}</code>).</p>\n"


def _hypothesis_table(doc_path: Path, root: Path) -> str:
    where = doc_path.parent
    name = where.relative_to(root).as_posix() if where != root else root.name
    rows = []
    hypotheses = _read_hypotheses(doc_path)
    # Most likely to hold first (Procedure 1's ranking), then the rest in their order.
    order = ranked(hypotheses) + [h for h in hypotheses if h.max_linking is None]
    for h in order:
        outcome, cls = _outcome(h)
        gli = "" if h.max_linking is None else f"{h.max_linking:.2f}"
        load = "" if h.load_g is None else f"{h.load_g:.2f}"
        finish = html.escape(h.finish or "")
        caged = {True: "held", False: "escaped"}.get(h.caged, "")
        link = " ".join(
            f'<a href="{html.escape(f.relative_to(root).as_posix())}">{label}</a>'
            for f, label in ((where / f"best_{h.key}.html", "recording"),
                             (where / f"best_{h.key}.png", "over time")) if f.exists())
        rows.append(f"<tr><td>{html.escape(h.key)}</td><td class=\"{cls}\">"
                    f"{html.escape(outcome)}</td><td>{finish}</td><td>{load}</td><td>{gli}</td>"
                    f"<td>{caged}</td><td>{link}</td></tr>")
    return (f"<h2>Hypotheses: {html.escape(name)}</h2>\n{_hand_line(doc_path)}"
            "<p>Most likely to hold first: by "
            "escape load (the load in g the frictionless grasp withstood), then max GLI.</p>"
            "\n<table><tr><th>key</th><th>outcome</th><th>finish</th>"
            "<th>escape load (x g)</th><th>max GLI</th><th>cage (no friction)</th>"
            "<th>recording</th></tr>\n"
            + "\n".join(rows) + "</table>")
