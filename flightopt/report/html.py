"""Small HTML writers for the report: escaped tables, any JSON value as nested tables, the page.

Everything is inline (one stylesheet in the page, no script, no remote resource), so the page
opens offline.
"""

from html import escape

__all__ = ["Html", "table", "json_html", "number", "page", "section"]

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:2em auto;max-width:72em;
 padding:0 1em;color:#1a1a1a;line-height:1.45}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}
th,td{border:1px solid #d0d0d0;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f2f2f2}td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
.ok{color:#0a6b0a;font-weight:600}.bad{color:#b00020;font-weight:600}.none{color:#777;font-style:italic}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #e0e0e0}figcaption{font-size:.9em;color:#444}
details summary{cursor:pointer;color:#333}math{font-size:1.05em}
nav a{margin-right:1em}
tr.stmt td{border-top:none;background:#fafafa}.formula{overflow-x:auto;max-width:68em}
"""


def number(x):
    """A number as text without losing it: integers as they are, floats to 4 significant
    digits (scientific when small or large)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return str(x)
    if isinstance(x, int):
        return str(x)
    if x == 0 or 1e-3 <= abs(x) < 1e5:
        return f"{x:.4g}"
    return f"{x:.3e}"


class Html(str):
    """Text that is already HTML (table cells holding it are not escaped)."""


def _td(value):
    """A table cell: HTML as is, numbers right-aligned, booleans as yes/no, None as a dash."""
    if isinstance(value, Html):
        return f"<td>{value}</td>"
    if isinstance(value, bool):
        return f'<td class="{"ok" if value else "bad"}">{"yes" if value else "no"}</td>'
    if isinstance(value, (int, float)):
        return f'<td class="num">{escape(number(value))}</td>'
    if value is None:
        return '<td class="none">—</td>'
    if not isinstance(value, str):
        return f"<td>{json_html(value)}</td>"
    return f"<td>{escape(value)}</td>"


def table(header, rows):
    """An HTML table of ``rows`` (sequences of plain values, :class:`Html` or JSON values)."""
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(_td(v) for v in r) + "</tr>" for r in rows)
    return Html(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")


def _is_scalar(v):
    return v is None or isinstance(v, (int, float, str, bool))


def _short_list(v):
    """A list of scalars as one line; long numeric ones as their count and range."""
    nums = [x for x in v if isinstance(x, (int, float)) and not isinstance(x, bool)]
    if len(v) <= 8:
        return "[" + ", ".join(number(x) for x in v) + "]"
    if len(nums) == len(v):
        return f"{len(v)} values in [{number(min(nums))}, {number(max(nums))}]"
    return f"{len(v)} entries"


def json_html(value, depth=0):
    """Any JSON value as HTML: dicts as field/value tables, lists of dicts as one table with a
    column per key, lists of scalars inline (long numeric ones summarised), arrays by their
    shape; nesting deeper than 3 levels folded into a <details>."""
    if _is_scalar(value):
        return Html(escape(number(value) if not isinstance(value, str) else value))
    if isinstance(value, list):
        if all(_is_scalar(v) for v in value):
            return Html(escape(_short_list(value)))
        if all(isinstance(v, list) and all(_is_scalar(x) for x in v) for v in value):
            return Html(escape(f"{len(value)} × {max(len(v) for v in value)} array"))
        if all(isinstance(v, dict) for v in value):
            keys = list(dict.fromkeys(k for v in value for k in v))
            return table(keys, [[_nested(v.get(k), depth) for k in keys] for v in value])
        return Html("<ul>" + "".join(f"<li>{json_html(v, depth + 1)}</li>" for v in value) + "</ul>")
    if depth >= 3:
        return Html(f"<details><summary>{len(value)} fields</summary>{json_html(value)}</details>")
    return table(["field", "value"], [[k, _nested(v, depth)] for k, v in value.items()])


def _nested(value, depth):
    return value if _is_scalar(value) else json_html(value, depth + 1)


def section(anchor, title, body):
    """A titled section the navigation bar links to."""
    return f'<section id="{escape(anchor)}"><h2>{escape(title)}</h2>{body}</section>'


def page(title, nav, body):
    """The whole HTML document (UTF-8, inline style, no script)."""
    links = "".join(f'<a href="#{escape(a)}">{escape(t)}</a>' for a, t in nav)
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{escape(title)}</title><style>{_CSS}</style></head>"
            f"<body><h1>{escape(title)}</h1><nav>{links}</nav>{body}</body></html>\n")
