"""The ``.. pydrake_system::`` directive of Drake's documentation, for our own systems: a YAML
block naming a system and its ports, drawn as a box with its inputs on the left and its
outputs on the right (HTML), or as text (other builders)."""

from __future__ import annotations

import html

import yaml
from docutils import nodes
from docutils.parsers.rst import Directive
from sphinx.util import logging

log = logging.getLogger(__name__)


def _ports(doc: dict, key: str) -> list[str]:
    return [str(p) for p in doc.get(key) or []]


def _html(name: str, inputs: list[str], outputs: list[str]) -> str:
    rows = max(len(inputs), len(outputs), 1)

    def cell(ports, i, side):
        text = html.escape(ports[i]) if i < len(ports) else ""
        arrow = "&rarr; " if side == "in" and text else ""
        tail = " &rarr;" if side == "out" and text else ""
        return f'<td class="pydrake-port-{side}">{arrow}{text}{tail}</td>'

    body = []
    for i in range(rows):
        middle = (f'<td class="pydrake-system-name" rowspan="{rows}">{html.escape(name)}</td>'
                  if i == 0 else "")
        body.append(f"<tr>{cell(inputs, i, 'in')}{middle}{cell(outputs, i, 'out')}</tr>")
    return ('<table class="pydrake-system" style="border-collapse: collapse; margin: 1em 0">'
            + "".join(body) + "</table>"
            '<style>.pydrake-system td{padding:2px 8px}'
            '.pydrake-port-in{text-align:right}'
            '.pydrake-system-name{border:2px solid #444;font-weight:bold;padding:8px 16px;'
            'text-align:center}</style>')


class PydrakeSystem(Directive):
    has_content = True

    def run(self):
        try:
            doc = yaml.safe_load("\n".join(self.content)) or {}
        except yaml.YAMLError as exc:
            raise self.error(f"pydrake_system: not YAML: {exc}") from None
        if not isinstance(doc, dict) or "name" not in doc:
            raise self.error("pydrake_system: the block needs a 'name' and its port lists")
        unknown = set(doc) - {"name", "input_ports", "output_ports"}
        if unknown:
            raise self.error(f"pydrake_system: unknown key(s) {', '.join(sorted(unknown))}")
        name = str(doc["name"])
        inputs, outputs = _ports(doc, "input_ports"), _ports(doc, "output_ports")
        text = "\n".join([f"{name}", "  inputs:  " + ", ".join(inputs or ["(none)"]),
                          "  outputs: " + ", ".join(outputs or ["(none)"])])
        return [nodes.raw("", _html(name, inputs, outputs), format="html"),
                nodes.literal_block(text, text, classes=["pydrake-system-text", "only-text"])]


def _drop_text_copy(app, doctree, docname):
    """HTML shows the drawn box; the text copy is for the other builders."""
    if app.builder.format == "html":
        for node in list(doctree.findall(nodes.literal_block)):
            if "only-text" in node.get("classes", []):
                node.parent.remove(node)


def setup(app):
    app.add_directive("pydrake_system", PydrakeSystem)
    app.connect("doctree-resolved", _drop_text_copy)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
