"""``flightopt reproduce ITEM``: recompute a numbered thesis result.

``--json`` is a flag (kept from the first release): the JSON object goes to stdout, as
``--json -`` does for the other commands, with the ``"schema"`` field of every JSON output.
``--all --json`` writes every item in one object (``{"items": {name: data}}``), the form
``flightopt report`` reads.
"""


import typer
from rich.table import Table

from .. import thesis
from . import _common, app

CMD = "flightopt reproduce"


@app.command("reproduce")
def reproduce_cmd(
    item: str = typer.Argument(None, help="Thesis item, e.g. ex8.1 (see --list)."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON (to stdout) instead of a "
                                 "table."),
    list_items: bool = typer.Option(False, "--list", help="List the reproducible items."),
    every: bool = typer.Option(False, "--all", help="Recompute every item."),
):
    """Recompute a thesis example, table or figure data from the library and print it."""
    names = [it.name for it in thesis.items()]
    if item is not None and item not in names:
        _common.usage_error(f"unknown thesis item {item!r}; known items: {', '.join(names)} "
                            "(see --list)", CMD)
    if every and item is not None:
        _common.usage_error("give an ITEM or --all, not both", CMD)
    if list_items or (item is None and not every):
        t = Table("item", "description")
        for it in thesis.items():
            t.add_row(it.name, it.description)
        _common.console().print(t)
        return
    todo = names if every else [item]
    with _common.progress("reproducing", "-" if as_json else None) as update:
        results = {}
        for i, name in enumerate(todo):
            update(i, len(todo), name)
            results[name] = thesis.reproduce(name)
    if as_json:
        payload = {"items": results} if every else {"item": item, **results[item]}
        _common.write_json("-", "reproduce", payload)
        return
    out = _common.console()
    for name in todo:
        if every:
            out.print(f"[bold]{name}[/bold]")
        out.print(thesis.render(name, results[name]), markup=False, highlight=False,
                  soft_wrap=True)
