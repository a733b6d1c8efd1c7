"""Report section: every validation case against its example file (the paper's Tables 3-5)."""

from __future__ import annotations

from pathlib import Path

from mbs.models import DATA_DIR


def section(out: Path, quick: bool, overrides: dict | None = None) -> str:
    """``overrides``: tractor parameters, applied to the tractor's cases."""
    from validation import cases
    from validation.validate import run_validation, write_validation
    parts = []
    for name in cases.names():
        case = cases.load(name)
        if not case.example_measured or (quick and not case.in_quick_report):
            continue
        res = run_validation(case, DATA_DIR.parent / case.example_measured,
                             overrides if case.model == "tractor" else None)
        target = write_validation(res, Path(out) / "validation" / name)
        rel = target.relative_to(out)
        parts.append(f"### {name}\n\n{case.description}. Measured: `{case.example_measured}` "
                     "(**synthetic**: see its header and validation/synthetic.py). "
                     f"Full output: [{rel}/index.md]({rel}/index.md).\n\n![overlay]({rel}/overlay.png)\n\n"
                     + "\n\n".join((target / f"{t}.md").read_text() for t in
                                   ("table3_peak", "table4_frequency", "table5_r", "standard_metrics")))
    return "\n\n".join(parts)
