"""``reproduce``: every claim of the registry judged on a fresh (or reused) run.

``reproduce(out)`` reads the claims (:func:`load_claims`) and the figure map, runs every
scenario they name into ``out/runs/<scenario>/`` (reusing a finished run whose scenario and
sources are unchanged, :mod:`armctl.report._runs`; the others side by side in worker
processes, :mod:`armctl.report._parallel`), judges each claim on its run's record and
writes ``out/index.html`` (one self-contained page) and ``out/report.json``.

``quick=True`` leaves out what takes minutes on two cores -- the kinds ``experiment``
(the 200 Hz real-time loop) and ``drawing``, and the scenarios of :data:`QUICK_SKIP` --
and lists their claims as "not run in --quick".  ``only`` keeps the topics named (a
topic's file name without ``.toml``) and the scenarios named (with the topics that read
them; a topic's other scenarios are then not run).
"""

import tomllib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from .._catalogue import raw_kind, scenario_dir
from .._io import check_creatable, make_out, write_json
from ..errors import InputError, unknown
from ..progress import Progress, as_progress
from ._claims import Topic, load_claims
from ._figures import load_figures
from ._html import write_html
from ._judge import judge
from ._parallel import default_jobs, run_scenarios
from ._report import Report
from ._runs import RunRecord, ensure_run, reusable

#: Scenarios ``--quick`` does not run besides the experiment and drawing kinds: the 7-DoF
#: WAM runs (rk4 at 0.5-1 ms over 10 s, about a minute each on two cores).
QUICK_SKIP = ("wam7-tj-pose", "wam7-gyro-pose", "wam7-tj-axis", "wam7-gyro-axis")

#: Kinds ``--quick`` does not run.
QUICK_SKIP_KINDS = ("experiment", "drawing")

NOT_IN_QUICK = "not run in --quick"
NOT_IN_ONLY = "not in --only"


def select(
    topics: tuple[Topic, ...], only: Iterable[str] | None
) -> tuple[tuple[Topic, ...], set[str]]:
    """The topics ``only`` keeps and the scenarios to run (all of theirs when ``only`` is
    ``None``; a name may be ``"a,b"``); an unknown name is an error with a did-you-mean."""
    every = {s for t in topics for s in t.scenarios}
    if only is None:
        return topics, every
    if isinstance(only, str):  # one name (or "a,b"), not its letters
        only = [only]
    names = [n.strip() for item in only for n in item.split(",") if n.strip()]
    if not names:
        raise InputError("--only: name at least one scenario or topic")
    by_name = {t.name: t for t in topics}
    kept: dict[str, Topic] = {}
    wanted: set[str] = set()
    for name in names:
        if name in by_name:
            kept[name] = by_name[name]
            wanted.update(by_name[name].scenarios)
        elif name in every:
            wanted.add(name)
            kept.update({t.name: t for t in topics if name in t.scenarios})
        else:
            raise unknown("scenario or topic for --only", name, [*by_name, *every])
    return tuple(t for t in topics if t.name in kept), wanted


def _skipped_in_quick(scenario: str) -> bool:
    raw = tomllib.loads((scenario_dir() / f"{scenario}.toml").read_text(encoding="utf-8"))
    return scenario in QUICK_SKIP or raw_kind(raw) in QUICK_SKIP_KINDS


def reproduce(
    out: str | Path,
    *,
    quick: bool = False,
    only: Iterable[str] | None = None,
    progress: Any = None,
    claims: str | Path | None = None,
    figures: str | Path | None = None,
    jobs: int | None = None,
) -> Report:
    """Run the scenarios of the claims, judge every claim, write ``out/index.html``.

    **Arguments:** ``out``: the report's folder (created; runs go to ``out/runs/``);
    ``quick``: leave out the long runs (module docstring); ``only``: topic or scenario
    names; ``progress``: as for :func:`armctl.run` (lines on stderr from the command
    line); ``claims``, ``figures``: another claims folder or figure map (tests); ``jobs``:
    the processes the runs go to (default: the CPUs this process may use, at most 4; 1:
    this process, one after another; :mod:`armctl.report._parallel`).
    """
    out = Path(out)
    check_creatable(out)
    prog: Progress = as_progress(progress)
    topics = load_claims(claims)
    figure_map = load_figures(figures)
    topics, wanted = select(topics, only)
    scenarios = sorted({s for t in topics for s in t.scenarios})
    not_run = {s: NOT_IN_ONLY for s in scenarios if s not in wanted}
    if quick:
        not_run.update({s: NOT_IN_QUICK for s in scenarios if _skipped_in_quick(s)})
    to_run = [s for s in scenarios if s not in not_run]
    animated = {t.animation: t.animation_method for t in topics if t.animation}
    make_out(out)
    done: dict[str, RunRecord] = {}
    fresh = []
    for name in to_run:
        gif = out / f"{name}.gif" if name in animated else None
        folder = out / "runs" / name
        if reusable(folder, name) is not None:
            done[name] = ensure_run(name, folder, prog, animation=gif, method=animated.get(name))
            prog.say(f"reproduce: {name}: reused the finished run in {folder}")
        else:
            fresh.append((name, folder, gif, animated.get(name)))
    echo = progress is not None and not getattr(progress, "quiet", False)
    done.update(run_scenarios(fresh, default_jobs() if jobs is None else jobs, prog, echo))
    runs = []
    for name in to_run:
        rec = done[name]
        if rec.error:
            prog.say(f"warning: {name}: {rec.error}")
        runs.append(rec)
    by_name = {r.scenario: r for r in runs}
    records = {r.scenario: r.metrics for r in runs if r.metrics is not None}
    outcomes = []
    for topic in topics:
        for claim in topic.claims:
            rec = by_name.get(claim.scenario)
            if rec is None:
                outcomes.append(judge(claim, None, not_run.get(claim.scenario, "")))
            elif rec.metrics is None:
                outcomes.append(judge(claim, {"status": f"failed: {rec.error}"}))
            else:
                outcomes.append(judge(claim, rec.metrics, records=records))
    report = Report(out, topics, tuple(outcomes), tuple(runs), not_run, figure_map, quick)
    write_json(out / "report.json", report.record())
    prog.stage("writing the report", lambda: write_html(report))
    return report
