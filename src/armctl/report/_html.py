"""The reproduction report as one self-contained HTML page (``DIR/index.html``).

No network: the style sheet is inline, there is no script and no web font, and every
image is a file inside ``DIR`` (the runs' figures under ``runs/``, the animations beside
the page) linked by a relative path.  The page holds a summary (claims per verdict, each
count in an element with id ``count-<verdict>``), then per topic the thesis's statements
and numbers beside armctl's, the verdicts with their explanations, the figures captioned
with their thesis figure numbers and the topic's animation where one was written.
"""

import html
import re
from pathlib import Path

from .. import __version__
from .._io import write_text
from ._claims import Topic
from ._figures import FigureEntry
from ._judge import (
    AGREES,
    AGREES_DIGITS,
    AGREES_MODEL,
    ERROR,
    KNOWN,
    NOT_RUN,
    SHOWN,
    UNEXPLAINED,
    VERDICTS,
    value_text,
)
from ._report import Report

_STYLE = """
body { font-family: sans-serif; max-width: 70em; margin: 1em auto; padding: 0 1em;
       color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em;
     border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; width: 100%; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.5em; vertical-align: top; text-align: left; }
th { background: #f2f2f2; }
table.summary { width: auto; }
.summary td { text-align: center; min-width: 7em; }
.summary td.n { font-weight: bold; font-size: 1.4em; }
.v { white-space: nowrap; font-weight: bold; }
.agrees { color: #17692c; } .known { color: #8a5a00; } .unexplained { color: #b00020; }
.notrun, .shown { color: #666; } .error { color: #b00020; font-style: italic; }
.note { color: #555; font-size: 0.9em; }
figure { display: inline-block; margin: 0.5em; max-width: 46%; vertical-align: top; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #444; }
"""

_CLASS = {
    AGREES_DIGITS: "agrees",
    AGREES_MODEL: "agrees",
    AGREES: "agrees",
    KNOWN: "known",
    UNEXPLAINED: "unexplained",
    NOT_RUN: "notrun",
    SHOWN: "shown",
    ERROR: "error",
}


def verdict_id(verdict: str) -> str:
    """The id suffix of a verdict's count: ``"differs (known cause)"`` -> ``differs-known-cause``."""
    return re.sub(r"[^a-z]+", "-", verdict).strip("-")


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _summary(report: Report) -> str:
    c = report.counts
    heads = "".join(f'<th class="v {_CLASS[v]}">{_e(v)}</th>' for v in VERDICTS)
    nums = "".join(f'<td class="n" id="count-{verdict_id(v)}">{c[v]}</td>' for v in VERDICTS)
    made = sum(not r.reused for r in report.runs)
    not_run = "".join(
        f"<li><code>{_e(s)}</code>: {_e(why)}</li>" for s, why in sorted(report.not_run.items())
    )
    lead = (
        f"<p><strong>{len(report.outcomes)} claims</strong> of theses 000 and 001 in "
        f"{len(report.topics)} topics: {c[AGREES_DIGITS]} agree to the printed digits, "
        f"{c[AGREES_MODEL]} within a modelling band, {c[AGREES]} hold as stated; "
        f"{c[KNOWN]} differ with a cause a computation backs, {c[UNEXPLAINED]} differ "
        f"unexplained (no computation backs a cause), {c[NOT_RUN]} not run; {c[SHOWN]} are "
        f"shown without a check (the thesis states no number)"
        + (f", {c[ERROR]} could not be judged" if c[ERROR] else "")
        + ".</p>"
    )
    return (
        lead + f'<table class="summary" id="summary"><tr><th>claims</th>{heads}</tr>'
        f'<tr><td class="n" id="count-all">{len(report.outcomes)}</td>{nums}</tr></table>'
        f'<p class="note">{len(report.runs)} scenarios run by this report ({made} run now, '
        f"{len(report.runs) - made} reused from finished runs of the same scenario and "
        f"armctl source){'; --quick' if report.quick else ''}.</p>"
        + (f"<p>Not run:</p><ul>{not_run}</ul>" if not_run else "")
    )


def _claims_table(report: Report, topic: Topic) -> str:
    rows = []
    for o in report.outcomes_of(topic):
        c = o.claim
        why = o.why()
        verdict = f'<span class="v {_CLASS[o.verdict]}">{_e(o.verdict)}</span>'
        if why:
            verdict += f'<br><span class="note">{_e(why)}</span>'
        rows.append(
            f'<tr id="claim-{_e(c.id)}"><td>{_e(c.where)}</td><td>{_e(c.statement)}</td>'
            f"<td>{_e(c.thesis_value or '(qualitative)')}</td>"
            f"<td>{_e(value_text(o.value, c.unit))}<br><span class='note'><code>"
            f"{_e(c.scenario)}</code> <code>{_e(c.metric)}</code></span></td>"
            f"<td>{_e(c.check.text(o.band))}</td><td>{verdict}</td></tr>"
        )
    head = (
        "<tr><th>where</th><th>the thesis says</th><th>thesis</th><th>armctl (this run)</th>"
        "<th>check</th><th>verdict</th></tr>"
    )
    return f"<table>{head}{''.join(rows)}</table>"


def topic_figures(report: Report, topic: Topic) -> list[tuple[str, str]]:
    """(path relative to the report, caption) of each figure of ``topic`` that its run
    wrote: the topic's own ``figures`` first, then the figure map's entries for its
    scenarios."""
    entries: dict[str, FigureEntry | None] = {f: None for f in topic.figures}
    for e in report.figure_map:
        if e.scenario in topic.scenarios:
            entries[f"{e.scenario}/{e.file}"] = e
    for key in list(entries):
        if entries[key] is None:
            scn, _, file = key.partition("/")
            entries[key] = next(
                (e for e in report.figure_map if e.scenario == scn and e.file == file), None
            )
    out = []
    for key, e in entries.items():
        scn, _, file = key.partition("/")
        if not (report.out / "runs" / scn / file).is_file():
            continue
        if e is not None:
            caption = f"Thesis {e.thesis}, {e.number}: {e.caption} (armctl: {key})"
        else:
            caption = f"{topic.title} (armctl: {key})"
        out.append((f"runs/{key}", caption))
    return out


def _runs(report: Report, topic: Topic) -> str:
    """The topic's scenarios, each linked to its run's record where it ran."""
    out = []
    for s in topic.scenarios:
        rec = report.run_of(s)
        if rec is not None and (rec.folder / "metrics.json").is_file():
            rel = (rec.folder / "metrics.json").relative_to(report.out).as_posix()
            out.append(f'<a href="{_e(rel)}"><code>{_e(s)}</code></a>')
        else:
            out.append(f"<code>{_e(s)}</code> ({_e(report.not_run.get(s, 'no record'))})")
    return ", ".join(out)


def _topic(report: Report, topic: Topic) -> str:
    parts = [f'<h2 id="topic-{_e(topic.name)}">{_e(topic.title)}</h2>']
    parts.append(
        f'<p class="note">Thesis {_e(topic.thesis)}; scenarios {_runs(report, topic)}.</p>'
    )
    parts.append(_claims_table(report, topic))
    figs = topic_figures(report, topic)
    if topic.animation:
        rec = report.run_of(topic.animation)
        if rec is not None and rec.animation is not None and rec.animation.is_file():
            rel = rec.animation.relative_to(report.out).as_posix()
            figs.append((rel, f"{topic.title}: animation of {topic.animation}"))
    for src, caption in figs:
        parts.append(
            f'<figure><img src="{_e(src)}" alt="{_e(caption)}" loading="eager">'
            f"<figcaption>{_e(caption)}</figcaption></figure>"
        )
    return "\n".join(parts)


def render_html(report: Report) -> str:
    """The page's text (see the module docstring)."""
    toc = "".join(
        f'<li><a href="#topic-{_e(t.name)}">{_e(t.title)}</a></li>' for t in report.topics
    )
    body = "\n".join(_topic(report, t) for t in report.topics)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        "<title>armctl: reproduction of theses 000 and 001</title>"
        f"<style>{_STYLE}</style></head><body>\n"
        "<h1>armctl: the theses' claims beside armctl's numbers</h1>"
        f'<p class="note">armctl {_e(__version__)}. Every armctl number below is read from '
        "the <code>metrics.json</code> record of a run made (or reused) by this report; each "
        "thesis number is the one the thesis prints.  A claim <em>agrees</em> when its check "
        "holds: to the thesis's printed digits, or within a modelling band whose source "
        "and size the verdict names; otherwise it <em>differs</em>, with a known cause "
        "only where a computation this report runs backs it (its numbers are shown), "
        "else <em>unexplained</em>.</p>"
        f"{_summary(report)}<h2>Topics</h2><ul>{toc}</ul>\n{body}\n</body></html>\n"
    )


def write_html(report: Report) -> Path:
    """Write ``report.out / "index.html"``; its path."""
    path = report.index
    write_text(path, render_html(report))
    return path
