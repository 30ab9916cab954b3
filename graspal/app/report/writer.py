"""The report: 000's curves and tables and 001's training results, from recorded runs alone (write_report, which
puts the query and train sections on one page and writes its Markdown, HTML, figures and CSVs)."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path

from graspal.app.report.ct import MeasuredCT, read_ct
from graspal.app.report.document import Bullets, Heading, Paragraph, to_html, to_markdown
from graspal.app.report.page import Report
from graspal.app.report.query_sections import paper_order, query_sections, runs_section
from graspal.app.report.runs import Problem, expand_multirun, load_sweep
from graspal.app.report.train_sections import train_sections
from graspal.app.rundir import RunDir
from graspal.core import atomic
from graspal.evaluation.curves import settings
from graspal.evaluation.significance import TESTS

TITLE = "graspal report"
CT_TITLE = f"{TITLE}, CT of the reference implementations"  # with a CT file (graspal.app.report.ct)
MARKDOWN, HTML = "report.md", "report.html"


def _recorded(what: str, values: Sequence[int | str | None], why: str) -> str:
    """A sentence naming the distinct recorded ``values`` of every job (None: its manifest predates the record), and
    how many jobs lack one: a report whose runs mix settings must not speak for all of them with some."""
    named = sorted({v for v in values if v is not None})
    if not named:
        return ""
    missing = sum(v is None for v in values)
    return (f" {what}: {', '.join(map(str, named))} ({why})" + (f"; not recorded for {missing} of {len(values)} run(s)"
                                                                if missing else "") + ".")


def _ct_line(ct: MeasuredCT | None, motivators: Iterable[str]) -> str:
    """The report's first line: which CT the Q_t axes and Table II use."""
    if ct is not None:
        return (f"CT: the reference implementations' CT from {ct.path}, measured on {ct.measured_on}, applied to "
                "every query.")
    named = any("implementation=" in m for m in motivators)
    return f"CT: measured in each episode (implementation=fast{', else as its motivator names it' if named else ''})."


def _root(dirs: Sequence[Path]) -> Path:
    """The directory runs are named relative to: their common parent (a lone job's parent)."""
    paths = [os.path.abspath(d) for d in dirs]
    common = os.path.commonpath(paths)
    return Path(common).parent if common in paths else Path(common)


def write_report(run_dirs: Sequence[Path], out_dir: Path, query_times: Sequence[float] = (30.0, 1.0), *,
                 test: str = "unpaired", count_update: bool = False, ct: Path | None = None) -> Path:
    """Write ``report.md``, ``report.html`` (images embedded), PNGs and CSVs into ``out_dir``.

    ``run_dirs`` are Hydra job dirs or directories holding them (a multirun dir: see
    :func:`expand_multirun`). ``test``: Table I's significance test, one of TESTS (000's unpaired
    randomization test, or the paired sign-flip test over shared seeds). ``count_update``: Q_t adds
    the network's update to CT (settings named Q_t+update). ``ct``: a CT file (graspal.app.report.ct) whose
    reference CT per motivator replaces every query's measured CT; a motivator it lacks is refused before
    anything is written. Every number comes from the recorded files; the same runs give the same bytes.
    Returns the Markdown file's path.
    """
    if not run_dirs:
        raise ValueError("run_dirs: expected at least one run directory")
    if test not in TESTS:
        raise ValueError(f"test={test!r}: expected one of {', '.join(TESTS)}")
    try:
        chosen = settings(query_times, count_update)
    except ValueError as err:
        raise ValueError(f"query_times={list(query_times)!r}: {err}") from None
    measured = None if ct is None else read_ct(ct)
    unique: dict[str, Path] = {}  # each job once, at its first place
    strays = []
    for d in map(Path, run_dirs):
        jobs = expand_multirun(d)
        for job in jobs:
            unique.setdefault(os.path.abspath(job), job)
        sweeping = RunDir(d).holder() if jobs != [d] else None
        if sweeping is not None:
            strays.append(Problem(d, "running", f"the sweep is still running (process {sweeping}): the jobs it"
                                  " has not started yet are not listed"))
        if not jobs:
            reason = f"{d}: no manifest.json or .hydra/ in it or below it; expected a graspal run or multirun dir"
            strays.append(Problem(d, "failed", reason))
    dirs = list(unique.values())
    sweep = load_sweep(dirs)
    problems = list(sweep.problems) + strays
    rep = Report(_root(dirs + [p.path for p in strays]), measured)
    names = {r.job.motivator for r in sweep.query}
    order = paper_order(names)
    if measured is not None:
        measured.check(order)
    episodes = {n: [r if measured is None else measured.apply(r) for r in sweep.query if r.job.motivator == n]
                for n in order}

    jobs = [r.job for r in (*sweep.query, *sweep.train)]
    tasks, tags = sorted({j.task_name for j in jobs if j.task_name}), sorted({t for j in jobs for t in j.tags})
    title = TITLE if measured is None else CT_TITLE
    rep.add(Heading(title, 1))
    if episodes:
        rep.add(Paragraph(_ct_line(measured, order)))
    rep.add(Paragraph(
        f"Written from the recorded runs alone: {len(dirs)} job dir(s), {len(sweep.query)} complete "
        f"episode(s) of {len(order)} motivator(s), {len(sweep.train)} training run(s), "
        f"{len(problems)} problem(s) listed under Runs." + (f" Task: {', '.join(tasks)}." if tasks else "")
        + (f" Tags: {', '.join(tags)}." if tags else "")
        + _recorded("Torch threads", [j.torch_threads or None for j in jobs], "results depend on the count")
        + _recorded("Torch kernels", [j.torch_kernels or None for j in jobs], "results depend on them")
        + _recorded("CPU", [j.cpu or None for j in jobs], "times depend on it")))
    runs_section(rep, episodes, sweep.budget, problems)
    if episodes:
        query_sections(rep, episodes, chosen, test)
    if sweep.train:
        train_sections(rep, sweep.train)
    rep.add(Heading("Files"), Bullets(tuple(sorted([*rep.files, MARKDOWN, HTML]))))

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rep.files[MARKDOWN] = to_markdown(rep.blocks).encode("utf-8")
    rep.files[HTML] = to_html(rep.blocks, title).encode("utf-8")
    for file, data in rep.files.items():
        atomic.write_bytes(out_dir / file, data)  # a full disk leaves the old file or none, never a cut one
    return out_dir / MARKDOWN
