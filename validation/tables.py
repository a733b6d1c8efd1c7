"""The paper's Tables 3-5 (and a table of the standard metrics) for any validation run.

Each table is a header and rows of cells; it is written as Markdown, CSV and LaTeX from the same data,
so a report, a spreadsheet and a paper show the same numbers.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path


@dataclass
class Table:
    name: str          # file stem, e.g. 'table3_peak'
    title: str
    header: list[str]
    rows: list[list]

    def cell(self, v, digits=2) -> str:
        if v is None:
            return "-"
        if isinstance(v, float):
            return f"{v:.{digits}f}"
        return str(v)

    def markdown(self) -> str:
        lines = [f"**{self.title}**", "", "| " + " | ".join(self.header) + " |", "|" + "---|" * len(self.header)]
        lines += ["| " + " | ".join(self.cell(v) for v in r) + " |" for r in self.rows]
        return "\n".join(lines)

    def latex(self) -> str:
        def esc(s):
            return str(s).replace("%", r"\%").replace("_", r"\_").replace("&", r"\&")
        cols = "l" + "r" * (len(self.header) - 1)
        body = [" & ".join(esc(self.cell(v)) for v in r) + r" \\" for r in self.rows]
        return "\n".join([r"\begin{table}[ht]", r"\centering", f"\\caption{{{esc(self.title)}}}",
                          f"\\begin{{tabular}}{{{cols}}}", r"\hline",
                          " & ".join(esc(h) for h in self.header) + r" \\", r"\hline", *body, r"\hline",
                          r"\end{tabular}", r"\end{table}", ""])

    def write(self, directory: Path) -> list[str]:
        directory = Path(directory)
        (directory / f"{self.name}.md").write_text(self.markdown() + "\n")
        (directory / f"{self.name}.tex").write_text(self.latex())
        with open(directory / f"{self.name}.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.header)
            w.writerows([["" if v is None else v for v in r] for r in self.rows])
        return [f"{self.name}.{ext}" for ext in ("md", "tex", "csv")]


def marks(comparable: bool, forced: bool, short: bool) -> str:
    """Table 4's markers after a frequency: '*' a comparable second oscillation, '+' a peak while the input
    still acts, '~' a window after the peak shorter than one period (the legend of the table)."""
    return ("*" if comparable else "") + ("+" if forced else "") + ("~" if short else "")


def paper_tables(results: dict) -> list[Table]:
    """Tables 3 (peak), 4 (frequency) and 5 (R), and the standard metrics, from ``run_validation`` results.

    ``results["windows"][channel_label][event_label]`` holds the metric dicts of
    :func:`validation.metrics.compare`; ``results["whole"][channel_label]`` the whole-period ones.
    """
    windows, whole = results["windows"], results["whole"]
    events = results["event_labels"]
    t3 = Table("table3_peak", "Peak correlation [%] and time shift sim - exp [s] (paper Table 3)",
               ["location"] + [f"{e}: corr. [%]" for e in events] + [f"{e}: shift [s]" for e in events], [])
    t4 = Table("table4_frequency", "Frequency after the peak, exp / sim [Hz] and correlation [%] (paper Table 4; "
               "* the window after the peak holds a second oscillation with at least half the energy of the "
               "followed one; + a curve's largest peak comes while the axle is still on the obstacle, so its "
               "window after the peak starts with the forced response; ~ a curve's window after the peak holds "
               "less than one period of the oscillation it follows, so the estimate extrapolates and a small "
               "change of the record can move it by 10 % or more)",
               ["location"] + [f"{e}: exp / sim [Hz]" for e in events] + [f"{e}: corr. [%]" for e in events], [])
    t5 = Table("table5_r", "R over each passage and over the whole run [%] (paper Table 5)",
               ["location"] + events + ["whole run"], [])
    ts = Table("standard_metrics", "Standard metrics over the whole run",
               ["location", "ISO 18571 rating", "grade", "corridor", "phase", "magnitude", "slope",
                "Sprague-Geers C", "Russell C", "Theil U", "NRMSE"], [])
    for ch, per_event in windows.items():
        t3.rows.append([ch] + [per_event[e]["peak_correlation_pct"] for e in events]
                       + [per_event[e]["peak_time_shift_s"] for e in events])
        freq = []
        for e in events:
            m = per_event[e]
            fe, fs = m["frequency_exp_hz"], m["frequency_sim_hz"]
            fd = m.get("frequency_after_peak") or {}
            two = marks(fd.get("comparable"), fd.get("forced"), fd.get("short"))
            freq.append(None if fe is None or fs is None else f"{fe:.2f} / {fs:.2f}{two}")
        t4.rows.append([ch] + freq + [per_event[e]["frequency_correlation_pct"] for e in events])
        t5.rows.append([ch] + [100 * per_event[e]["r"] for e in events] + [100 * whole[ch]["r"]])
        w = whole[ch]
        iso = w["iso18571"]
        ts.rows.append([ch, iso["rating"], iso["grade"], iso["corridor"], iso["phase"], iso["magnitude"],
                        iso["slope"], w["sprague_geers"]["c"], w["russell"]["c"], w["theil_u"], w["nrmse"]])
    return [t3, t4, t5, ts]
