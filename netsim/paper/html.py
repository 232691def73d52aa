"""``report.html``: the report as one self-contained page.

:func:`write_html` turns ``report.md`` (:mod:`netsim.paper.report`, the one text of the
report) into a page that needs nothing beside it: the summary tables first, as in
``report.md``; each figure section's "Paper: ... Measured: ..." paragraph as two columns,
the paper's claim beside what this run measured; every figure embedded as a PNG data URI
with its caption; and under each figure a ``<details>`` block holding the resolved config
that made it (every value used, itself runnable with ``netsim run``), with a download link.

Only the standard library: :func:`html.escape` and :mod:`base64`.  The page loads no
external resource (no CDN, no fonts, no script); its Content-Security-Policy
(:data:`POLICY`) makes a browser refuse one if it ever were added.  Only the subset of
Markdown that ``report.md`` uses is understood (:func:`markdown_to_html`): headings,
paragraphs, ``- `` lists, ``|`` tables, images alone on a line and inline code.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Mapping
from pathlib import Path

from netsim import atomic
from netsim.errors import NetsimError

__all__ = ["POLICY", "figure_configs", "markdown_to_html", "write_html"]

#: The page's Content-Security-Policy: nothing is fetched, images only from data URIs,
#: style only from the page's own ``<style>``.
POLICY = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"

_STYLE = """
body { font-family: sans-serif; max-width: 72em; margin: 1em auto; padding: 0 1em;
       line-height: 1.4; color: #111; background: #fff; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; }
th { background: #eee; }
td { font-family: monospace; }
code, pre { font-family: monospace; background: #f4f4f4; }
pre { padding: 0.5em; overflow-x: auto; font-size: 0.8em; max-height: 40em; }
.claim { display: grid; grid-template-columns: 1fr 1fr; gap: 1em; margin: 0.5em 0 1em; }
.claim > div { border-left: 4px solid #888; padding: 0 0.8em; }
.claim > .measured { border-left-color: #2a7; }
.claim h4 { margin: 0.3em 0; }
figure { margin: 1em 0 2em; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-style: italic; margin: 0.3em 0; }
details { margin: 0.3em 0; }
summary { cursor: pointer; }
"""

_IMAGE = re.compile(r"^!\[(?P<alt>[^\]]*)\]\((?P<src>[^)\s]+)\)$")
_HEADING = re.compile(r"^(?P<hashes>#{1,6})\s+(?P<text>.*)$")
_MEASURED = re.compile(r"\s(?=(?:Measured\b[^:]{0,40}|Here):)")


def _inline(text: str) -> str:
    """Escape ``text`` and turn ``code`` spans into ``<code>``."""
    parts = text.split("`")
    out = []
    for i, part in enumerate(parts):
        esc = html.escape(part, quote=False)
        out.append(f"<code>{esc}</code>" if i % 2 and i < len(parts) - 1 else esc)
    if len(parts) % 2 == 0:  # an unpaired backquote stays one
        out[-1] = "`" + out[-1]
    return "".join(out)


def _paragraph(text: str) -> str:
    """A paragraph; "Paper: ... Measured: ..." becomes the claim beside the measurement."""
    if text.startswith("Paper:"):
        parts = _MEASURED.split(text, maxsplit=1)
        if len(parts) == 2:
            claim, measured = parts[0].removeprefix("Paper:").strip(), parts[1].strip()
            claim = claim[:1].upper() + claim[1:]
            return ('<div class="claim"><div class="paper"><h4>The paper</h4><p>'
                    f"{_inline(claim)}</p></div><div class=\"measured\"><h4>This run</h4>"
                    f"<p>{_inline(measured)}</p></div></div>")
    return f"<p>{_inline(text)}</p>"


def _table(rows: list[str]) -> str:
    cells = [[c.strip() for c in row.strip().strip("|").split("|")] for row in rows]
    body = [r for r in cells[1:] if not set("".join(r)) <= set("-: ")]
    head = "".join(f"<th>{_inline(c)}</th>" for c in cells[0])
    lines = "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>"
                    for r in body)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{lines}</tbody></table>"


def _data_uri(mime: str, data: bytes) -> str:
    return f"data:{mime};base64," + base64.b64encode(data).decode("ascii")


def _figure(alt: str, src: str, images: Mapping[str, bytes],
            configs: Mapping[str, tuple[str, str]]) -> str:
    if src not in images:
        raise NetsimError(f"report.md shows {src!r}, which is not among the figures "
                          f"({', '.join(sorted(images)) or 'none'})", key=src)
    img = (f'<img src="{_data_uri("image/png", images[src])}" alt="{html.escape(alt)}">')
    parts = [f"<figure>{img}<figcaption>{_inline(alt)}</figcaption>"]
    if src in configs:
        label, text = configs[src]
        name = f"{label}.resolved.yaml"
        link = (f'<a download="{html.escape(name)}" '
                f'href="{_data_uri("text/yaml", text.encode("utf-8"))}">download '
                f"{html.escape(name)}</a>")
        parts.append(f"<details><summary>The config that made it: "
                     f"{html.escape(label)} (resolved: every value used; runnable with "
                     f"<code>netsim run {html.escape(name)}</code>)</summary>"
                     f"<p>{link}</p><pre>{html.escape(text, quote=False)}</pre></details>")
    parts.append("</figure>")
    return "".join(parts)


def markdown_to_html(markdown: str, images: Mapping[str, bytes] | None = None,
                     configs: Mapping[str, tuple[str, str]] | None = None) -> str:
    """The body of a page for the Markdown subset ``report.md`` is written in.

    ``images`` maps each image source named in the text to its PNG bytes (embedded as
    data URIs); ``configs`` maps an image source to ``(label, resolved config text)``,
    shown in a ``<details>`` block under the figure.  An image missing from ``images`` is
    an error.

    Examples
    --------
    >>> body = markdown_to_html("# Title\\n\\n| a | b |\\n|---|---|\\n| 1 | `x<y` |\\n\\n"
    ...                         "Paper: one maximum.  Measured: 99 % of the votes.")
    >>> print(body.replace("><", ">\\n<"))  # doctest: +NORMALIZE_WHITESPACE
    <h1>Title</h1>
    <table>
    <thead>
    <tr>
    <th>a</th>
    <th>b</th>
    </tr>
    </thead>
    <tbody>
    <tr>
    <td>1</td>
    <td>
    <code>x&lt;y</code>
    </td>
    </tr>
    </tbody>
    </table>
    <div class="claim">
    <div class="paper">
    <h4>The paper</h4>
    <p>One maximum.</p>
    </div>
    <div class="measured">
    <h4>This run</h4>
    <p>Measured: 99 % of the votes.</p>
    </div>
    </div>
    >>> png = bytes.fromhex("89504e470d0a1a0a")
    >>> fig = markdown_to_html("![Figure 1: a test](f1.png)", {"f1.png": png},
    ...                        {"f1.png": ("exp", "a: 1\\n")})
    >>> fig.count("data:image/png;base64,iVBORw0KGgo="), "<pre>a: 1\\n</pre>" in fig
    (1, True)
    >>> markdown_to_html("![lost](nowhere.png)")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: nowhere.png: report.md shows 'nowhere.png', which is not ...
    """
    images = images or {}
    configs = configs or {}
    out: list[str] = []
    para: list[str] = []
    items: list[str] = []
    rows: list[str] = []

    def flush() -> None:
        if para:
            out.append(_paragraph(" ".join(para)))
            para.clear()
        if items:
            out.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in items) + "</ul>")
            items.clear()
        if rows:
            out.append(_table(rows))
            rows.clear()

    for raw in markdown.splitlines():
        line = raw.strip()
        kind = ("blank" if not line else "row" if line.startswith("|") else
                "item" if line.startswith("- ") else "heading" if _HEADING.match(line) else
                "image" if _IMAGE.match(line) else "text")
        pending = "row" if rows else "item" if items else "text" if para else None
        if pending is not None and kind != pending:
            flush()
        if kind == "row":
            rows.append(line)
        elif kind == "item":
            items.append(line[2:])
        elif kind == "text":
            para.append(line)
        elif kind == "heading":
            m = _HEADING.match(line)
            level = len(m["hashes"])
            out.append(f"<h{level}>{_inline(m['text'])}</h{level}>")
        elif kind == "image":
            m = _IMAGE.match(line)
            out.append(_figure(m["alt"], m["src"], images, configs))
    flush()
    return "\n".join(out)


def figure_configs(runs: Mapping, figures: Mapping[int, Path]) -> dict[str, tuple[str, str]]:
    """{figure file name: (experiment name, resolved config text)}: the run that made each
    figure, read from its config's ``paper_figure`` ("Figures 6, 7, 8").

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from netsim.spec.config import load_config
    >>> runs = {n: SimpleNamespace(sim=SimpleNamespace(  # stand-ins for RigidRun
    ...     experiment=load_config(f"configs/{n}.yaml", ["stimulus.n_frames=3"])))
    ...     for n in ("experiment1", "experiment2")}
    >>> made = figure_configs(runs, {n: Path(f"figure{n}.png") for n in range(6, 13)})
    >>> {name: label for name, (label, _) in made.items()}  # doctest: +NORMALIZE_WHITESPACE
    {'figure6.png': 'experiment1', 'figure7.png': 'experiment1', 'figure8.png': 'experiment1',
     'figure9.png': 'experiment2', 'figure10.png': 'experiment2',
     'figure11.png': 'experiment2', 'figure12.png': 'experiment2'}
    >>> "n_frames: 3" in made["figure6.png"][1]  # the values this run used
    True
    """
    from netsim.rundir import resolved_config
    from netsim.spec.yamlio import dump_yaml

    made = {}
    for name, run in runs.items():
        exp = run.sim.experiment
        numbers = {int(n) for n in re.findall(r"\d+", exp.config.get("paper_figure") or "")}
        text = dump_yaml(resolved_config(exp))
        for number, path in figures.items():
            if number in numbers:
                made[Path(path).name] = (name, text)
    return dict(sorted(made.items(), key=lambda kv: int(re.sub(r"\D", "", kv[0]) or 0)))


def write_html(runs: Mapping, figures: Mapping[int, Path], out: Path) -> Path:
    """Write ``out/report.html`` from ``out/report.md`` and the figures beside it,
    atomically.

    ``runs`` and ``figures`` are :func:`~netsim.paper.report.write_report`'s; every image
    ``report.md`` shows is embedded, and those in ``figures`` get the resolved config of
    the run that made them (:func:`figure_configs`).

    Examples
    --------
    A report of one figure (``netsim figures`` writes the real one: ``report.md`` by
    :func:`~netsim.paper.report.write_report`, then this page):

    >>> import tempfile
    >>> from types import SimpleNamespace
    >>> from netsim.spec.config import load_config
    >>> out = Path(tempfile.mkdtemp())
    >>> _ = (out / "figure6.png").write_bytes(bytes.fromhex("89504e470d0a1a0a"))  # a stand-in
    >>> _ = (out / "report.md").write_text("# A report\\n\\n## Summary\\n\\n"
    ...     "| a | b |\\n|---|---|\\n| 1 | 2 |\\n\\n### Figure 6\\n\\n"
    ...     "Paper: the input.  Here: its tracks.\\n\\n"
    ...     "![Figure 6: the tracks](figure6.png)\\n")
    >>> runs = {"experiment1": SimpleNamespace(sim=SimpleNamespace(  # stand-in for RigidRun
    ...     experiment=load_config("configs/experiment1.yaml")))}
    >>> page = write_html(runs, {6: out / "figure6.png"}, out).read_text(encoding="utf-8")
    >>> page.count('<img src="data:image/png;base64,'), page.count("<details>")
    (1, 1)
    >>> page.index("<table>") < page.index('<div class="claim">') < page.index("<figure>")
    True
    >>> "http" in page.replace("http-equiv", "")  # nothing fetched
    False
    """
    out = Path(out)
    markdown = (out / "report.md").read_text(encoding="utf-8")
    # Every image report.md shows, read from beside it (a figure a later section adds is
    # embedded too); one that is missing is an error of markdown_to_html.
    names = {m["src"] for line in markdown.splitlines() if (m := _IMAGE.match(line.strip()))}
    images = {name: (out / name).read_bytes() for name in names if (out / name).is_file()}
    body = markdown_to_html(markdown, images, figure_configs(runs, figures))
    title = next((line[2:] for line in markdown.splitlines() if line.startswith("# ")),
                 "netsim report")
    page = ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f'<meta http-equiv="Content-Security-Policy" content="{POLICY}">\n'
            '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n"
            f"<body>\n{body}\n</body>\n</html>\n")
    path = out / "report.html"
    atomic.write_text(path, page)
    return path
