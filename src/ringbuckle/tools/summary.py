"""The one-screen summary of a comparison (:func:`format_report`)."""

from __future__ import annotations

import math


def _fmt_diff(d):
    rel = "mismatch" if d.rel == math.inf and d.ratio == math.inf else f"rel {d.rel:.2e}"
    where = f" at {d.row}" if d.row else ""
    n = f" ({d.count} cells)" if d.count > 1 else ""
    tol = f" [tol: {d.tol}]" if d.tol else ""
    chaos = " [chaotic by design]" if d.chaotic else ""
    return f"{d.column}{where}: A={d.a} B={d.b} {rel}{n}{tol}{chaos}"


def format_report(reports, settings, show=1):
    """Human-readable lines: how cells were judged, one line per file (its worst column and
    the tolerance it was judged at), its problems (rows only in one side, columns), then the verdict.
    """
    cost = "" if settings.exact else ("; cost columns count" if settings.strict_cost else "; cost columns reported only")
    lines = [f"judged by: {settings.describe()}{cost}; B is the reference"]
    declared = settings.meta is not None
    for r in reports:
        status = "ok  " if r.ok else "FAIL"
        what = {"table": f"{r.rows} rows", "json": f"{r.rows} keys"}.get(r.kind, r.kind)
        if r.kind == "table" and declared and not r.declared:
            what += ", undeclared"
        worst = [d for d in r.diffs if d.ratio > 1 and not d.cost]
        head = f"{status} {r.name} ({what})"
        if r.ok and r.diffs:
            head += f"; worst {_fmt_diff(r.diffs[0])}"
        elif r.ok:
            head += "; identical" if r.kind in ("table", "json") else ""
        lines.append(head)
        lines += [f"     {p}" for p in r.problems]
        lines += [f"     differs: {_fmt_diff(d)}" for d in worst[:show]]
        if len(worst) > show:
            more = ", ".join(d.column for d in worst[show:show + 6])
            lines.append(f"     ... {len(worst) - show} more column(s) differ: {more}"
                         + (" ..." if len(worst) > show + 6 else ""))
        lines += [f"     (not failing) {_fmt_diff(d)}" for d in r.ignored[:show]]
    bad = [r.name for r in reports if not r.ok]
    chaotic = sorted({r.name for r in reports if any(d.chaotic and d.ratio > 1 and not d.cost for d in r.diffs)})
    tail = f"{'DIFFER' if bad else 'AGREE'}: {len(reports) - len(bad)} of {len(reports)} files agree"
    if bad:
        tail += f"; failing: {', '.join(bad)}"
    if chaotic:
        tail += f" (chaotic by design: {', '.join(chaotic)})"
    lines.append(tail)
    return lines
