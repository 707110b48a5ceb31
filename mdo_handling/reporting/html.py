"""``report.html``: the run's ``report.md`` as one self-contained page.

The page is made from the same Markdown (Python-Markdown with its ``tables`` and ``toc``
extensions, rather than a converter of our own): every figure is embedded as a base64
PNG data URI, so the file can be mailed or archived alone; a table of contents of the
sections opens the page; every table sorts by a click on a column head (numbers
numerically, including the engineering notation ``-844.1e-6``). No script or style is
fetched from anywhere.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto;
       padding: 0 1em; color: #222; line-height: 1.45; }
h1 { border-bottom: 2px solid #444; } h2 { border-bottom: 1px solid #bbb; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.88em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
th { background: #eef; cursor: pointer; user-select: none; }
th.sorted-asc::after { content: " \\25B2"; } th.sorted-desc::after { content: " \\25BC"; }
tr:nth-child(even) td { background: #fafafa; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
blockquote { border-left: 5px solid #d9822b; background: #fff4e5; margin: 1em 0;
             padding: 0.5em 1em; }
nav.toc { background: #f4f4f8; border: 1px solid #ddd; padding: 0.5em 1.5em; }
code { background: #f2f2f2; padding: 0 0.2em; }
"""

SORT_SCRIPT = """
function cellValue(td) {
  var t = td.textContent.trim();
  var n = Number(t.replace(/^\\+/, ''));
  return t !== '' && !isNaN(n) ? n : t.toLowerCase();
}
document.querySelectorAll('td').forEach(function (td) {
  if (typeof cellValue(td) === 'number') { td.classList.add('num'); }
});
document.querySelectorAll('table').forEach(function (table) {
  table.querySelectorAll('th').forEach(function (th, col) {
    th.addEventListener('click', function () {
      var body = table.tBodies[0];
      var rows = Array.from(body.rows);
      var asc = !th.classList.contains('sorted-asc');
      table.querySelectorAll('th').forEach(function (h) {
        h.classList.remove('sorted-asc', 'sorted-desc'); });
      th.classList.add(asc ? 'sorted-asc' : 'sorted-desc');
      rows.sort(function (a, b) {
        var x = cellValue(a.cells[col]), y = cellValue(b.cells[col]);
        if (typeof x === typeof y) { return (x < y ? -1 : x > y ? 1 : 0) * (asc ? 1 : -1); }
        return (typeof x === 'number' ? -1 : 1) * (asc ? 1 : -1);
      });
      rows.forEach(function (r) { body.appendChild(r); });
    });
  });
});
window.addEventListener('load', function () {
  var imgs = Array.from(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  document.body.setAttribute('data-figures', imgs.length);
  document.body.setAttribute('data-figures-decoded', ok);
});
"""


def _embed_images(body_html: str, folder: Path) -> str:
    """Replace each ``<img ... src="figures/x.png">`` by a data URI of the PNG (missing
    files stay). Done on the HTML, after the Markdown conversion, so that the converter
    does not scan the encoded images (its inline patterns are slow on long lines)."""
    def embed(m: re.Match) -> str:
        src = html.unescape(m.group(1))
        path = folder / src
        if not path.is_file():
            return m.group(0)
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        return f'src="data:image/png;base64,{data}"'

    return re.sub(r'src="([^"\s]+\.png)"', embed, body_html)


def report_html(markdown_text: str, folder: str | Path, title: str = "") -> str:
    """Return the self-contained HTML page of a report's Markdown.

    Parameters
    ----------
    markdown_text : str
        The report (``report.md``).
    folder : str or Path
        The run folder, against which the figure paths are resolved.
    title : str
        Page title (default: the report's first heading).
    """
    import markdown

    folder = Path(folder)
    first = next((ln.lstrip("# ").strip() for ln in markdown_text.splitlines()
                  if ln.startswith("# ")), "mdo-handling report")
    md = markdown.Markdown(extensions=["tables", "toc", "sane_lists"],
                           extension_configs={"toc": {"toc_depth": "2-3"}})
    body = _embed_images(md.convert(markdown_text), Path(folder))
    toc = f'<nav class="toc"><strong>Contents</strong>{md.toc}</nav>'
    # the table of contents goes after the title (the first <h1>)
    body = re.sub(r"(</h1>)", r"\1" + toc.replace("\\", "\\\\"), body, count=1) \
        if "</h1>" in body else toc + body
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title or first)}</title><style>{STYLE}</style></head>"
            f"<body>{body}<script>{SORT_SCRIPT}</script></body></html>\n")


def write_report_html(folder) -> Path | None:
    """Write ``report.html`` beside a run folder's ``report.md`` (None without one)."""
    md_path = folder.path("report.md")
    if not md_path.is_file():
        return None
    return folder.write_text("report.html",
                             report_html(md_path.read_text(encoding="utf-8"), folder.root))
