"""A self-contained HTML report: the scenario, the summary tables and the plots
(embedded as PNG data), readable offline.

The page checks itself when it loads: it sets ``data-check`` on <body> to
"images=N loaded=N tables=M empty=K", which a headless browser can read back.
"""

from __future__ import annotations

import base64
import html
import io

from vtirun.post.table import Table

_CHECK = """<script>
window.addEventListener("load", () => {
  const imgs = [...document.images];
  const loaded = imgs.filter(i => i.complete && i.naturalWidth > 0).length;
  const tables = [...document.querySelectorAll("table")];
  const empty = tables.filter(t => t.tBodies.length === 0 || t.tBodies[0].rows.length === 0).length;
  document.body.dataset.check = `images=${imgs.length} loaded=${loaded} tables=${tables.length} empty=${empty}`;
});
</script>"""

_STYLE = """<style>
body { font-family: sans-serif; margin: 2em; max-width: 80em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.85em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }
th { background: #eee; }
pre { background: #f6f6f6; padding: 1em; overflow-x: auto; font-size: 0.8em; }
img { max-width: 100%; }
</style>"""


def table_html(t: Table) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in t.header())
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in t.cells())
    legend = f"<p>{html.escape(t.legend)}</p>" if t.legend else ""
    return (f"<h3>{html.escape(t.title)}</h3><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
            f"{legend}")


def png_data(draw) -> str:
    """draw(file-like) -> writes a PNG; returns an <img> with the PNG embedded."""
    buf = io.BytesIO()
    draw(buf)
    return f'<img alt="plot" src="data:image/png;base64,{base64.b64encode(buf.getvalue()).decode()}">'


def page(title: str, sections: list[tuple[str, list[str]]], scenario_yaml: str = "") -> str:
    """The HTML page: sections of (heading, html parts), then the scenario text."""
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>{_STYLE}"
             f"</head><body><h1>{html.escape(title)}</h1>"]
    for heading, items in sections:
        parts.append(f"<h2>{html.escape(heading)}</h2>" + "".join(items))
    if scenario_yaml:
        parts.append(f"<h2>Scenario</h2><pre>{html.escape(scenario_yaml)}</pre>")
    parts.append(_CHECK + "</body></html>")
    return "".join(parts)


def run_page(run, uses, traffic) -> str:
    """The report of one run (a :class:`~vtirun.result.Result`): forces with the P1/P2
    table and plots, the sleeper ends and trackbed, and settlement when ``uses`` (LawUse
    list) is given."""
    from vtirun.post import plots
    from vtirun.post import settlement_table as st
    from vtirun.post.run_tables import run_tables

    s = run.summary()
    tables = run_tables(s, ["wheels", "impacts", "sleepers"])
    wheels = sorted(set(run.impact_wheel.tolist())) or [0]
    force_figs = [png_data(lambda f, w=w: plots.contact_force(run, w, f)) for w in wheels]
    force_figs += [png_data(lambda f: plots.trajectory(run, wheels[0], f)),
                   png_data(lambda f: plots.spectrum(run, wheels[0], f))]
    sleeper_figs = [png_data(lambda f: plots.sleeper_displacement(s, f)), png_data(lambda f: plots.ballast(s, f)),
                    png_data(lambda f: plots.trackbed_stiffness(s, f))]
    sections = [("Forces", [table_html(t) for t in tables[:2]] + force_figs),
                ("Sleepers and trackbed", sleeper_figs + [table_html(tables[2])])]
    if s.baseplate_pad_force_max is not None:  # an indirect fixing: the rail pads' and baseplate pads' forces
        sections.append(("Rail seats", [table_html(run_tables(s, ["seats"])[0])]))
    if uses:
        kind = "per_100_days" if traffic else "per_1e6_passes"
        sections.append(("Settlement", [
            png_data(lambda f: plots.settlement(s, {u.label: st.rates(s, u, traffic)[kind] for u in uses},
                                                kind.replace("_", " "), f)),
            table_html(st.run_table(s, uses, traffic))]))
    return page(f"vtirun report: {run.name}", sections, run.scenario_yaml)


def settle_page(h) -> str:
    """The report of a settle file (h: a :class:`~vtirun.result.SettleHistory`): the
    settled state — the plot of settlement along the panel per block and against time,
    the table per block and the table per sleeper end — then the last VTI run's sleeper
    ends and trackbed."""
    from vtirun.post import plots
    from vtirun.post import settle_history as sh
    from vtirun.post.run_tables import sleeper_table

    s = h.last
    sections = [("Settled state", [png_data(lambda f: plots.settle_history(h, f)), table_html(sh.history_table(h)),
                                   table_html(sh.ends_table(h))]),
                ("The last block's VTI run", [png_data(lambda f: plots.ballast(s, f)), table_html(sleeper_table(s))])]
    return page(f"vtirun settlement report: {h.name}", sections, h.scenario_yaml)


def study_page(name: str, cases, summaries: dict, uses, traffic, scenario_yaml: str, trials=None) -> str:
    """The report of a study: the cases' forces, P2 and the largest ballast force against
    the first swept parameter, and settlement when ``uses`` is given. ``cases`` is the
    study's table of cases (:func:`vtirun.io.study.read_all`); ``trials`` (a Table) an
    optimisation's trials, shown first."""
    import numpy as np

    from vtirun.post import plots
    from vtirun.post import settlement_table as st
    from vtirun.post.cases import forces_table

    t = cases
    ok = [n for n, s_ in enumerate(t.status) if s_ == "ok"]
    first = next(iter(t.params), None)
    items = [table_html(forces_table(t.ids, t.status, t.params, summaries))]
    if first is not None and np.all(np.isfinite([t.values[first][n] for n in ok])):
        xs = np.array([t.values[first][n] for n in ok])
        for metric, unit, fn, k in (("P2", "kN", lambda s_: np.nanmax(s_.p2) if s_.p2.size else np.nan, 1e-3),
                                    ("max ballast force", "kN",
                                     lambda s_: s_.envelopes["max_ballast_force"].max(), 1e-3)):
            ys = np.array([fn(summaries[t.ids[n]]) * k for n in ok])
            if np.any(np.isfinite(ys)):
                items.append(png_data(lambda f, ys=ys, metric=metric, unit=unit: plots.study_quantity(
                    xs, ys, f"{first} [SI]", f"{metric} [{unit}]", f"{metric} against {first}", f)))
    if uses:
        items.append(table_html(st.study_table(t.ids, t.status, t.params, summaries, uses, traffic)))
    sections = [("Trials", [table_html(trials)])] if trials is not None else []
    return page(f"vtirun study report: {name}", sections + [("Cases", items)], scenario_yaml)
