"""``success.png``, ``failures.png`` and ``report.html``: the charts, and one self-contained
page with the table, the charts and a thumbnail per episode linked to its run folder.

Everything the page shows is inlined (images as data URIs), so it can be mailed or archived
alone; only the links to the run folders are relative to the evaluation folder. Once every
thumbnail has loaded, a script sets ``data-thumbnails-loaded`` on ``<body>`` (the browser test
reads it).
"""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Any

import numpy as np

from langmp.agent.records import write_json_atomically
from langmp.eval.failures import FailureMode
from langmp.eval.tables import Table


def plot_failures(table: Table, path: Path) -> Path:
    """Grouped bars: the number of failed episodes per failure mode, for each method."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    counts = table.failure_counts()
    modes = list(FailureMode)
    x = np.arange(len(table.methods), dtype=np.float64)
    width = 0.8 / len(modes)
    figure, axes = plt.subplots(figsize=(max(5.0, 1.4 * len(table.methods) + 2), 3.6))
    for i, mode in enumerate(modes):
        heights = [counts[m.name][mode.value] for m in table.methods]
        axes.bar(x + (i - (len(modes) - 1) / 2) * width, heights, width, label=mode.value)
    axes.set_xticks(x, [m.column for m in table.methods])
    axes.set_ylabel("failed episodes")
    axes.set_title("Failure modes per method")
    axes.yaxis.set_major_locator(MaxNLocator(integer=True))
    top = max((max(c.values(), default=0) for c in counts.values()), default=0)
    axes.set_ylim(0, max(1, top) * 1.15)
    axes.legend(fontsize=7)
    return _save(figure, path)


def plot_success(table: Table, path: Path) -> Path:
    """Grouped bars: each task's success rate, for each method (Table I as a chart)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.arange(len(table.tasks), dtype=np.float64)
    width = 0.8 / len(table.methods)
    figure, axes = plt.subplots(figsize=(max(5.0, 0.9 * len(table.tasks) + 2), 3.6))
    cells = {label: c for label, _, c in table.rows()}
    for i, method in enumerate(table.methods):
        rates = [cells[t.name][method.name].rate_pct or 0.0 for t in table.tasks]
        axes.bar(x + (i - (len(table.methods) - 1) / 2) * width, rates, width, label=method.column)
    axes.set_xticks(x, [t.name for t in table.tasks], rotation=30, ha="right", fontsize=7)
    axes.set_ylim(0, 105)
    axes.set_ylabel("success rate (%)")
    axes.set_title("Success per task")
    axes.legend(fontsize=7)
    return _save(figure, path)


def _save(figure: Any, path: Path) -> Path:
    import matplotlib.pyplot as plt

    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".tmp.png")
    figure.savefig(temporary, dpi=110)
    plt.close(figure)
    temporary.replace(path)
    return path


def _data_uri(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em; color: #222; }
table.results { border-collapse: collapse; margin: 1em 0; }
table.results th, table.results td { border: 1px solid #bbb; padding: 0.25em 0.6em; }
table.results td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.aggregate td { font-weight: bold; background: #f2f2f2; }
.episodes { display: flex; flex-wrap: wrap; gap: 0.6em; }
figure.episode { margin: 0; width: 200px; font-size: 0.8em; }
figure.episode img { width: 192px; border: 3px solid #c33; }
figure.episode.success img { border-color: #3a3; }
"""

_SCRIPT = """
(function () {
  const images = Array.from(document.querySelectorAll("img.thumbnail"));
  const done = () => images.filter((i) => i.complete && i.naturalWidth > 0).length;
  const settle = () => {
    if (images.every((i) => i.complete)) {
      document.body.dataset.thumbnailsLoaded = String(done());
    }
  };
  images.forEach((i) => {
    i.addEventListener("load", settle);
    i.addEventListener("error", settle);
  });
  settle();
})();
"""


def render_html(table: Table, out: Path, charts: dict[str, Path]) -> str:
    e = html.escape
    judged = {m.name: m.uses_judge for m in table.methods}
    head = "".join(f"<th>{e(h)}</th>" for h in ["task", "tags", *(m.column for m in table.methods)])
    rows = []
    for label, tags, cells in table.rows():
        css = "" if tags else ' class="aggregate"'
        values = "".join(
            f'<td class="num">{e(cells[m.name].text(judged[m.name]))}</td>' for m in table.methods
        )
        rows.append(f"<tr{css}><td>{e(label)}</td><td>{e(', '.join(tags))}</td>{values}</tr>")
    figures = "".join(
        f'<figure><img class="chart" alt="{e(name)}" src="{_data_uri(path)}"></figure>'
        for name, path in charts.items()
    )
    episodes = []
    for r in table.records:
        status = "success" if r.success else (r.failure_mode or "failed")
        thumbnail = out / r.thumbnail if r.thumbnail else None
        image = (
            f'<img class="thumbnail" alt="{e(r.run_folder)}" src="{_data_uri(thumbnail)}">'
            if thumbnail is not None and thumbnail.is_file()
            else "<span>no thumbnail</span>"
        )
        css = "episode success" if r.success else "episode"
        episodes.append(
            f'<figure class="{css}"><a href="{e(r.run_folder)}/">{image}</a><figcaption>'
            f"{e(r.method)} · {e(r.task)} · seed {r.seed}: {e(status)}</figcaption></figure>"
        )
    provenance = "".join(f"<li>{e(line)}</li>" for line in table.provenance.lines())
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>langmp eval</title><style>{_STYLE}</style></head><body>"
        f'<h1>Tasks and performances</h1><ul class="provenance">{provenance}</ul>'
        "<p>Success rate in % over the trials; in parentheses the mean number of feedback "
        "rounds ((-): the method takes no feedback).</p>"
        f'<table class="results" id="results"><thead><tr>{head}</tr></thead>'
        f"<tbody>{''.join(rows)}</tbody></table>"
        f"<h2>Charts</h2>{figures}"
        f'<h2>Episodes ({len(table.records)})</h2><div class="episodes">{"".join(episodes)}</div>'
        f"<script>{_SCRIPT}</script></body></html>\n"
    )


def write_report(table: Table, out: Path) -> Path:
    """``success.png``, ``failures.png`` and ``report.html`` in ``out``."""
    charts = {
        "success per task": plot_success(table, out / "success.png"),
        "failure modes per method": plot_failures(table, out / "failures.png"),
    }
    path = out / "report.html"
    write_json_atomically(path, render_html(table, out, charts))
    return path
