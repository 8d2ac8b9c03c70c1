"""A small Markdown-to-HTML converter for the limited Markdown the report emits.

Supported (see :mod:`busctrl.report.context`): ATX headings, paragraphs, ``-``/``*``
bullet lists, pipe tables with a ``|---|`` separator row, images on their own line,
fenced code blocks, and inline ``**bold**``, ``*italic*``, `` `code` `` and links
``[text](url)``; a backslash before one of ``\\`*_[]()!#|`` shows that character as
it is (:func:`escape_inline` adds the backslashes arbitrary text, such as an error
message, needs).
Everything else is shown as text (HTML-escaped). Images whose target is a local PNG
file are embedded as base64 data URIs, so the HTML is self-contained.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

__all__ = ["escape_inline", "heading_anchor", "markdown_to_html", "html_document"]

_IMAGE = re.compile(r"^!\[(?P<alt>[^\]]*)\]\((?P<src>[^)\s]+)\)\s*$")
_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
_LIST = re.compile(r"^\s*[-*]\s+(.*)$")
_TABLE_SEP = re.compile(r"^\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*$")
#: Characters a backslash makes literal.
_ESCAPABLE = "\\`*_[]()!#|"
_ESCAPED = re.compile(r"\\([" + re.escape(_ESCAPABLE) + r"])")
#: The characters inline markup interprets in running text (links and images need a ``[``).
_INLINE_SPECIAL = "\\`*[]"
#: Stands for an escaped character while the inline markup is rendered (a private-use code point).
_HOLD = "\ue000"


def escape_inline(text: str) -> str:
    """``text`` with a backslash before every character that inline markup would interpret.

    For running text (a paragraph, a list item), not for table cells or line starts.

    Examples
    --------
    >>> escape_inline("A*x = b (a [singular] matrix)")
    'A\\\\*x = b (a \\\\[singular\\\\] matrix)'
    """
    return "".join("\\" + c if c in _INLINE_SPECIAL else c for c in text)


def _inline(text: str) -> str:
    """Escape ``text`` and render inline code, bold, italic and links."""
    held: list[str] = []

    def hold(m: re.Match[str]) -> str:
        held.append(m.group(1))
        return _HOLD

    text = _ESCAPED.sub(hold, text.replace(_HOLD, ""))
    out = _render_inline(text)
    if not held:
        return out
    chars = iter(held)
    return re.sub(_HOLD, lambda _: html.escape(next(chars)), out)


def _render_inline(text: str) -> str:
    parts = re.split(r"(`[^`]+`)", text)
    out = []
    for part in parts:
        if len(part) >= 2 and part.startswith("`") and part.endswith("`"):
            out.append(f"<code>{html.escape(part[1:-1])}</code>")
            continue
        s = html.escape(part, quote=False)
        s = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", lambda m: f'<a href="{html.escape(m.group(2))}">{m.group(1)}</a>', s)
        s = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", s)
        s = re.sub(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])", r"<em>\1</em>", s)
        out.append(s)
    return "".join(out)


def _split_row(line: str) -> list[str]:
    line = line.strip()
    if line.startswith("|"):
        line = line[1:]
    if line.endswith("|") and not line.endswith("\\|"):
        line = line[:-1]
    cells = re.split(r"(?<!\\)\|", line)
    return [c.strip().replace("\\|", "|") for c in cells]


def _image(alt: str, src: str, base_dir: Path | None) -> str:
    target = src
    if base_dir is not None and not re.match(r"^[a-z]+:", src):
        path = base_dir / src
        if path.suffix.lower() == ".png" and path.is_file():
            target = "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")
        else:
            raise FileNotFoundError(f"report image {src!r} not found in {base_dir}")
    return f'<figure><img src="{html.escape(target)}" alt="{html.escape(alt)}"></figure>'


def heading_anchor(title: str) -> str:
    """The ``id`` a heading gets in :func:`markdown_to_html`, for a link ``[title](#id)`` to it.

    Examples
    --------
    >>> heading_anchor("Natural frequencies (Table 4)")
    'natural-frequencies-table-4'
    """
    return re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")


def markdown_to_html(text: str, *, base_dir: Path | None = None) -> str:
    """Convert the report's Markdown to an HTML fragment.

    Parameters
    ----------
    text : str
        Markdown (the subset in the module docstring).
    base_dir : pathlib.Path, optional
        Folder of the images; local PNGs are embedded as base64. A referenced local
        image that does not exist raises ``FileNotFoundError``.

    Returns
    -------
    str
        HTML body fragment.

    Examples
    --------
    >>> markdown_to_html("# Title\\n\\nSome **bold** text.")
    '<h1 id="title">Title</h1>\\n<p>Some <strong>bold</strong> text.</p>'
    """
    lines = text.splitlines()
    out: list[str] = []
    i = 0
    paragraph: list[str] = []

    def flush() -> None:
        if paragraph:
            out.append("<p>" + _inline(" ".join(s.strip() for s in paragraph)) + "</p>")
            paragraph.clear()

    while i < len(lines):
        line = lines[i]
        if line.strip().startswith("```"):
            flush()
            block = []
            i += 1
            while i < len(lines) and not lines[i].strip().startswith("```"):
                block.append(lines[i])
                i += 1
            out.append("<pre><code>" + html.escape("\n".join(block)) + "</code></pre>")
            i += 1
            continue
        if not line.strip():
            flush()
            i += 1
            continue
        m = _HEADING.match(line)
        if m:
            flush()
            level, title = len(m.group(1)), m.group(2)
            out.append(f'<h{level} id="{heading_anchor(title)}">{_inline(title)}</h{level}>')
            i += 1
            continue
        m = _IMAGE.match(line.strip())
        if m:
            flush()
            out.append(_image(m.group("alt"), m.group("src"), base_dir))
            i += 1
            continue
        if line.lstrip().startswith("|") and i + 1 < len(lines) and _TABLE_SEP.match(lines[i + 1].strip()):
            flush()
            head = _split_row(line)
            rows = []
            i += 2
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                rows.append(_split_row(lines[i]))
                i += 1
            cells = "".join(f"<th>{_inline(c)}</th>" for c in head)
            body = "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in rows)
            out.append(f"<table><thead><tr>{cells}</tr></thead><tbody>{body}</tbody></table>")
            continue
        if _LIST.match(line):
            flush()
            items = []
            while i < len(lines) and (_LIST.match(lines[i]) or (lines[i].startswith("  ") and lines[i].strip()
                                                                and items)):
                m = _LIST.match(lines[i])
                if m:
                    items.append(m.group(1))
                else:
                    items[-1] += " " + lines[i].strip()
                i += 1
            out.append("<ul>" + "".join(f"<li>{_inline(t)}</li>" for t in items) + "</ul>")
            continue
        paragraph.append(line)
        i += 1
    flush()
    return "\n".join(out)


_STYLE = """
body { font-family: system-ui, -apple-system, Segoe UI, Helvetica, Arial, sans-serif; max-width: 62rem;
       margin: 2rem auto; padding: 0 1rem; line-height: 1.45; color: #222; }
h1, h2, h3 { line-height: 1.2; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2rem; margin-top: 2.5rem; }
table { border-collapse: collapse; margin: 1rem 0; font-size: .92rem; }
th, td { border: 1px solid #bbb; padding: .25rem .55rem; text-align: right; }
th:first-child, td:first-child { text-align: left; } th { background: #f0f0f0; }
figure { margin: 1rem 0 .3rem 0; } img { max-width: 100%; }
code { background: #f4f4f4; padding: 0 .2rem; } pre { background: #f4f4f4; padding: .6rem; overflow-x: auto; }
"""


def html_document(markdown: str, *, title: str, base_dir: Path | None = None) -> str:
    """A complete, self-contained HTML page for ``markdown`` (styles inline, images embedded)."""
    body = markdown_to_html(markdown, base_dir=base_dir)
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n{body}\n</body>\n</html>\n")
