"""The project's notes on the printed paper, as the report links to them.

The notes are ``docs/paper-notes.md`` in the repository, shipped in the package (so that
``slipfast reproduce`` can put them beside its report wherever it runs). Sections are addressed
by their headings' anchors, made the way GitHub and the documentation site make them, so one
link works in the repository, on the site and in the report.
"""

from __future__ import annotations

import html
import re
from importlib import resources

FILE_NAME = "paper-notes.md"


def text() -> str:
    """The notes' Markdown source."""
    return (resources.files("slipfast") / "paper_notes.md").read_text(encoding="utf-8")


def anchor(heading: str) -> str:
    """The anchor of a heading: lower case, punctuation dropped, spaces made hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def headings(source: str | None = None) -> list[str]:
    """The section headings (``## …``) of the notes, in order."""
    return re.findall(r"^## (.+?)\s*$", text() if source is None else source, re.M)


def link(heading: str, base: str = FILE_NAME) -> str:
    """The link to a section; a heading the notes do not have is a bug, not a user error."""
    if heading not in headings():
        raise LookupError(f"the paper notes have no section {heading!r}")
    return f"{base}#{anchor(heading)}"


def _inline(line: str) -> str:
    out = html.escape(line, quote=False)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)
    return re.sub(r"(?<![*\w])\*([^*]+)\*(?![*\w])", r"<em>\1</em>", out)


def to_html(source: str | None = None) -> str:
    """The notes as an HTML fragment: sections get their anchors as ids.

    Only what the notes use is rendered: headings, paragraphs and fenced code blocks.
    """
    lines = (text() if source is None else source).splitlines()
    parts: list[str] = []
    paragraph: list[str] = []

    def flush() -> None:
        if paragraph:
            parts.append("<p>" + " ".join(_inline(x) for x in paragraph) + "</p>")
            paragraph.clear()

    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("```"):
            flush()
            end = next((j for j in range(i + 1, len(lines)) if lines[j].startswith("```")), None)
            stop = len(lines) if end is None else end
            code = "\n".join(lines[i + 1 : stop])
            parts.append(f"<pre><code>{html.escape(code, quote=False)}</code></pre>")
            i = stop + 1
            continue
        if line.startswith("#"):
            flush()
            level = len(line) - len(line.lstrip("#"))
            title = line[level:].strip()
            # The notes' title sits under the report's own heading: one level down.
            tag = f"h{min(level + 1, 6)}"
            parts.append(f'<{tag} id="{anchor(title)}">{_inline(title)}</{tag}>')
        elif line.strip():
            paragraph.append(line.strip())
        else:
            flush()
        i += 1
    flush()
    return "\n".join(parts)
