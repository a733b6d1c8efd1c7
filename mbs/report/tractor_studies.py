"""Report section: the tractor on ISO 5008 tracks, the three case studies and the speed profile (paper 001,
Figures 13-18), each with a table of this model's finding beside the paper's."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs.comfort import bands
from mbs.report import style
from mbs.studies import tractor_rides as R

MOUNT_LABELS = {"front_bushing_left": "left front bushing", "front_bushing_right": "right front bushing",
                "rear_spring_damper_left": "left spring-damper", "rear_spring_damper_right": "right spring-damper"}


SEAT_ISOLATION_FROM_HZ = 2.5    # paper: the seat suspension reduces vibration 'in the 2.5 Hz band and higher'
SEAT_IN_PART_HZ = 10.0          # 'in part': it reduces from 2.5 Hz through the suspension's range, to at least 10 Hz


def studies(quick: bool, overrides: dict | None = None) -> dict:
    """The stored runs this section draws: {key: Study}."""
    return {"rides": R.study(quick, overrides)}


TIE_DB = 0.5   # bands this close to the maximum count as peak bands too: less than a band level's scatter here


def peak_bands(r, ch, within_db: float = TIE_DB) -> list[float]:
    lv = np.asarray(r[f"{ch}_band_level_dB"])
    return [float(f) for f, L in zip(np.asarray(r["band_nominal_Hz"]), lv) if L >= lv.max() - within_db]


def bands_text(fs) -> str:
    return " and ".join(f"{f:g}" for f in fs) + " Hz" + (f" (within {TIE_DB:g} dB)" if len(fs) > 1 else "")


def dominant_band(r, ch):
    lv = np.asarray(r[f"{ch}_band_level_dB"])
    return float(np.asarray(r["band_nominal_Hz"])[int(np.argmax(lv))]), float(bands.total_level_db(lv))


def seat_figure(out, r) -> str:
    fig, ax = style.figure(1, 1)
    f = np.asarray(r["seat_Wk_bands_nominal_Hz"])
    ax.bar(np.arange(len(f)), r["seat_Wk_weighted_rms_m_s2"], color="tab:green", label="seat, Wk-weighted")
    ax.set_xticks(np.arange(len(f))[::2])
    ax.set_xticklabels([f"{x:g}" for x in f[::2]])
    ax.set_xlabel("one-third-octave band [Hz]")
    ax.set_ylabel("weighted r.m.s. acceleration [m/s$^2$]")
    ax2 = ax.twinx()
    ax2.plot(np.arange(len(f)), r["seat_Wk_factor"], "k.-", label="Wk weighting factor")
    ax2.set_ylabel("weighting factor [-]")
    ax2.grid(False)
    ax.legend(loc="upper left")
    ax2.legend(loc="upper right")
    ax.set_title("Driver seat on the ISO 5008 rough track (cf. paper Figure 14)")
    style.save(fig, out, "tractor_iso5008_seat_wk")
    return "![seat Wk](tractor_iso5008_seat_wk.png)"


def transmission_figure(out, r, stem, title) -> str:
    nominal = np.asarray(r["band_nominal_Hz"])
    fig, axes = style.figure(3, 2, height_in=7.5, sharex=True)
    for ax, (mount, label) in zip(axes[:2].flat, MOUNT_LABELS.items()):
        body, cab = r[f"body_{mount}_band_level_dB"], r[f"cabin_{mount}_band_level_dB"]
        ax.plot(nominal, body, "r.-", label="tractor body")
        ax.plot(nominal, cab, "m.-", label="cabin mount")
        ax.plot(nominal, r["cabin_floor_band_level_dB"], "b.-", label="cabin floor")
        ax.plot(nominal, r["seat_band_level_dB"], "g.-", label="seat")
        ax.set_title(label)
        ax.set_ylabel("level [dB re 1e-6 m/s$^2$]")
        style.band_axis(ax, nominal)
    axes[0, 0].legend(fontsize=7)
    ax = axes[2, 0]
    for mount, label in MOUNT_LABELS.items():
        ax.plot(nominal, bands.level_increment(r[f"body_{mount}_band_level_dB"], r[f"cabin_{mount}_band_level_dB"]),
                ".-", label=label)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_title("increment body -> cabin mount")
    ax.set_ylabel("increment [dB]")
    ax.legend(fontsize=7)
    style.band_axis(ax, nominal)
    ax = axes[2, 1]
    ax.plot(nominal, bands.level_increment(r["cabin_floor_band_level_dB"], r["seat_band_level_dB"]), "g.-")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_title("increment cabin floor -> seat")
    ax.set_ylabel("increment [dB]")
    style.band_axis(ax, nominal)
    fig.suptitle(title)
    style.save(fig, out, stem)
    return f"![{stem}]({stem}.png)"


def case_figure(out, runs_, channel, stem, title) -> str:
    fig, ax = style.figure(1, 1)
    for label, r in runs_:
        ax.plot(r["band_nominal_Hz"], r[f"{channel}_band_level_dB"], ".-", label=label)
    style.band_axis(ax, np.asarray(runs_[0][1]["band_nominal_Hz"]))
    ax.set_ylabel("level [dB re 1e-6 m/s$^2$]")
    ax.set_title(title)
    ax.legend()
    style.save(fig, out, stem)
    return f"![{stem}]({stem}.png)"


def _band_level(r, ch, lo, hi):
    f = np.asarray(r["band_nominal_Hz"])
    sel = (f >= lo - 1e-9) & (f <= hi + 1e-9)
    return float(bands.total_level_db(np.asarray(r[f"{ch}_band_level_dB"])[sel]))


def speed_figure(out, res) -> str:
    fig, ax = style.figure(1, 1)
    for key, label in (("speed-constant", "constant 6 km/h"), ("speed-mild", "6 -> 5 km/h over the big bump"),
                       ("speed-strong", "6 -> 4 km/h over the big bump")):
        if key in res:
            r = res[key]
            ax.plot(r["time_s"], r["body_rear_spring_damper_left_az_m_s2"], label=label)
    ax.axvspan(12.8, 15.6, color="0.9", zorder=0, label="front axle slows over the big bump")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("$a_z$ [m/s$^2$]")
    ax.set_title("Tractor body at the left spring-damper, bump track (cf. paper Figure 13)")
    ax.legend(fontsize=7)
    style.save(fig, out, "tractor_speed_profile")
    return "![speed profile](tractor_speed_profile.png)"


def section(out: Path, quick: bool, results: dict) -> str:
    res = results["rides"]
    base = res["rough"]
    parts = []
    note = (" Levels on the surrogate are not comparable with ISO 5008 measurements; give the official "
            "ordinates with `road = \"iso5008-rough:file=PATH\"` in data/studies/tractor_iso5008.toml.") \
        if base["surrogate"] else ""
    window = f"{base['window_s'][0]:.1f}-{base['window_s'][1]:.1f} s"
    parts.append(f"{base['road']} at {base['speed_km_h']:g} km/h; spectra over {window} (front axle on the "
                 f"track to {R.settings()['rough.run_out_s']:g} s after the rear axle left it).{note}"
                 + (f" `--quick`: only the first {R.QUICK_TRACK_S:g} s of the track, bands from "
                    f"{base['band_f_min_Hz']:g} Hz." if quick else ""))
    sw = base["seat_Wk"]
    rows = [["rough", base["speed_km_h"], sw["aw_m_s2"], sw["vdv_m_s1_75"], sw["mtvv_m_s2"], sw["crest_factor"],
             sw["A8_m_s2"], sw["comfort"]]]
    if "smooth" in res:
        s2 = res["smooth"]["seat_Wk"]
        rows.append(["smooth", res["smooth"]["speed_km_h"], s2["aw_m_s2"], s2["vdv_m_s1_75"], s2["mtvv_m_s2"],
                     s2["crest_factor"], s2["A8_m_s2"], s2["comfort"]])
    header = ["ISO 5008 track", "speed [km/h]", "seat a_w [m/s2]", "VDV [m/s1.75]", "MTVV [m/s2]",
              "crest factor", "A(8) [m/s2] (8 h)", "comfort reaction (ISO 2631-1)"]
    style.write_csv(out / "tractor_iso5008_comfort.csv", header, rows)
    parts += ["### Seat comfort on the ISO 5008 tracks", style.markdown_table(header, rows)]
    parts += ["### Weighted seat spectrum (Figure 14)", seat_figure(out, base)]
    parts += ["### Vibration transmission (Figure 15)",
              transmission_figure(out, base, "tractor_iso5008_transmission",
                                  "ISO 5008 rough track: unweighted one-third-octave spectra")]
    if "smooth" in res:
        parts += [transmission_figure(out, res["smooth"], "tractor_iso5008_smooth_transmission",
                                      "ISO 5008 smooth track, 12 km/h")]

    # findings beside the paper's
    f_body = peak_bands(base, "body_front_bushing_left")
    inc_front = bands.level_increment(base["body_front_bushing_left_band_level_dB"],
                                      base["cabin_front_bushing_left_band_level_dB"])
    nominal = np.asarray(base["band_nominal_Hz"])
    i16 = [i for i, f in enumerate(nominal) if f in (16.0, 20.0)]
    hi_band = (nominal >= 6.3) & (nominal <= 125)
    inc_seat = bands.level_increment(base["cabin_floor_band_level_dB"], base["seat_band_level_dB"])
    seat_band = nominal >= SEAT_ISOLATION_FROM_HZ
    seat_worst = int(np.flatnonzero(seat_band)[np.argmax(inc_seat[seat_band])])
    rising = np.flatnonzero(seat_band & (inc_seat >= 0))          # the first band from 2.5 Hz that does not reduce
    first_up = int(rising[0]) if rising.size else len(nominal)
    seat_below = float(nominal[first_up - 1]) if first_up > int(np.flatnonzero(seat_band)[0]) else 0.0
    seat_f = np.asarray(base["seat_Wk_bands_nominal_Hz"])
    seat_peak = float(seat_f[int(np.argmax(base["seat_Wk_weighted_rms_m_s2"]))])
    findings = [
        ["body spectrum peak band", "2.5 Hz", bands_text(f_body),
         ("yes" if len(f_body) == 1 else "in part (tie)") if 2.5 in f_body else "no",
         f"yes: 2.5 Hz is the only band within {TIE_DB:g} dB of the maximum; in part: one of several"],
        ["body -> cabin increment at the front bushings, 16 and 20 Hz", "> 20 dB",
         ", ".join(f"{inc_front[i]:.1f} dB" for i in i16), "yes" if all(inc_front[i] > 20 for i in i16) else "no",
         "yes: both bands above 20 dB"],
        ["body -> cabin increment at the front bushings, 6.3-125 Hz", ">= 5 dB in every band",
         f"{np.min(inc_front[hi_band]):.1f} dB at least", "yes" if np.min(inc_front[hi_band]) >= 5 else "no",
         "yes: the smallest band increment 6.3-125 Hz at least 5 dB"],
        ["weighted seat spectrum maximum", "1.6-3.15 Hz bands", f"{seat_peak:g} Hz",
         "yes" if 1.6 <= seat_peak <= 3.15 else "no", "yes: the largest Wk-weighted band in 1.6-3.15 Hz"],
        ["cabin floor -> seat increment from the 2.5 Hz band up", "the seat suspension reduces (Figure 15)",
         f"below 0 dB from 2.5 to {seat_below:g} Hz; {inc_seat[seat_worst]:+.1f} dB at most ({nominal[seat_worst]:g} Hz)"
         if seat_below else f"{inc_seat[seat_worst]:+.1f} dB at most ({nominal[seat_worst]:g} Hz)",
         "yes" if inc_seat[seat_worst] < 0 else ("in part" if seat_below >= SEAT_IN_PART_HZ else "no"),
         f"yes: below 0 dB in every band from 2.5 Hz up; in part: from 2.5 Hz up to at least {SEAT_IN_PART_HZ:g} Hz"],
    ]

    # case study 1: tyres
    c1 = [("1.6 bar", base)] + [(k.split("-")[1].replace("bar", " bar"), r) for k, r in res.items()
                                if k.startswith("tyres-")]
    parts += ["### Case study 1: tyre pressure (Figure 16)",
              case_figure(out, c1, "body_front_bushing_left", "tractor_case1_tyres",
                          "Tractor body at the left front bushing, two tyre pressures")]
    if len(c1) > 1:
        (_, La), (_, Lb) = dominant_band(base, "body_front_bushing_left"), dominant_band(c1[-1][1], "body_front_bushing_left")
        fa, fb = peak_bands(base, "body_front_bushing_left"), peak_bands(c1[-1][1], "body_front_bushing_left")
        findings += [["case 1: dominant body band, 1.6 -> 1.0 bar", "2.5 -> 2 Hz",
                      f"{bands_text(fa)} -> {bands_text(fb)}",
                      "yes" if (fa, fb) == ([2.5], [2.0]) else ("in kind" if max(fb) < max(fa) else "no"),
                      "yes: the same single bands; in kind: the dominant band moves down"],
                     ["case 1: total unweighted level, 1.6 -> 1.0 bar", "124.92 -> 126.15 dB (+1.23)",
                      f"{La:.2f} -> {Lb:.2f} dB ({Lb - La:+.2f})",
                      "yes" if abs((Lb - La) - 1.23) <= 0.5 else ("in kind" if Lb > La else "no"),
                      "yes: the change within 0.5 dB of +1.23 dB (a band level's scatter here); in kind: it rises"]]
    # case study 2: front bushings
    c2 = sorted([(1.0, base)] + [(float(k.rsplit("-", 1)[1]), r) for k, r in res.items()
                                 if k.startswith("front-bushing-damping-")])
    parts += ["### Case study 2: front bushing damping (Figure 17)",
              case_figure(out, [(f"{100 * f:g} %", r) for f, r in c2], "cabin_rear_spring_damper_left",
                          "tractor_case2_front_bushings", "Cabin at the left spring-damper, front bushing damping")]
    lv2 = [(f, _band_level(r, "cabin_rear_spring_damper_left", 8.0, 12.5)) for f, r in c2]
    findings.append(["case 2: cabin level 8-12.5 Hz at the left spring-damper vs bushing damping",
                     "strongly dependent; less damping, more level",
                     ", ".join(f"{100 * f:g} %: {L:.1f} dB" for f, L in lv2),
                     "yes" if all(a[1] > b[1] for a, b in zip(lv2, lv2[1:])) else "no",
                     "yes: the level falls at every step of damping"])
    # case study 3: rear spring-dampers
    c3 = sorted([(1.0, base)] + [(float(k.rsplit("-", 1)[1]), r) for k, r in res.items()
                                 if k.startswith("rear-damping-")])
    parts += ["### Case study 3: rear spring-damper damping (Figure 18)",
              case_figure(out, [(f"{100 * f:g} %", r) for f, r in c3], "cabin_rear_spring_damper_left",
                          "tractor_case3_rear_spring_dampers", "Cabin at the left spring-damper, spring-damper damping")]
    if 1.6 >= base["band_f_min_Hz"]:
        lv3 = [(f, _band_level(r, "cabin_rear_spring_damper_left", 1.6, 1.6)) for f, r in c3]
        spread = max(L for _, L in lv3) - min(L for _, L in lv3)
        findings.append(["case 3: cabin 1.6 Hz band vs spring-damper damping",
                         "minimal difference; 80 % lowest, 120 % highest",
                         ", ".join(f"{100 * f:g} %: {L:.2f} dB" for f, L in lv3),
                         ("yes" if all(a[1] < b[1] for a, b in zip(lv3, lv3[1:])) else "small, other order")
                         if spread < 1.0 else f"no ({spread:.1f} dB spread)",
                         "yes: spread below 1 dB and the level rises with damping"])
    # speed profile
    parts += ["### Speed profile over the big bump (Figure 13)", speed_figure(out, res)]
    peaks = []
    for key in ("speed-constant", "speed-mild", "speed-strong"):
        if key in res:
            r = res[key]
            t = np.asarray(r["time_s"])
            a = np.asarray(r["body_rear_spring_damper_left_az_m_s2"])
            sel = (t >= 12.8) & (t <= 16.5)
            peaks.append([key.split("-")[1], float(np.max(np.abs(a[sel]))), float(t[sel][np.argmax(np.abs(a[sel]))])])
    parts.append(style.markdown_table(["speed over the big bump", "peak |a_z| body, left spring-damper [m/s2]",
                                       "at [s]"], peaks))
    if len(peaks) > 1:
        findings.append(["speed profile: the big-bump response depends on the speed", "strongly (Figure 13)",
                         f"peak {peaks[0][1]:.2f} -> {peaks[-1][1]:.2f} m/s2, {peaks[-1][2] - peaks[0][2]:+.2f} s later",
                         "in kind" if abs(peaks[-1][1] / peaks[0][1] - 1) > 0.05 else "no",
                         "in kind: the peak changes by more than 5 % (the paper gives no number)"])
    header = ["finding", "paper", "this model", "agrees", "criterion"]
    style.write_csv(out / "tractor_studies_vs_paper.csv", header, findings)
    parts += ["### Findings beside the paper", style.markdown_table(header, findings),
              "Where it does not agree: the track is a surrogate (the standard's ordinates are copyrighted), the "
              "tyre, bushing and damper curves are documented stand-ins for the paper's missing Figures 4, 5 and 7, "
              "and the default tyre has no belt dynamics (the rigid ring's effect: section 'three tyre models side by "
              "side'); docs/tractor.md discusses each row.",
              "Real-time factors of these rides: " + ", ".join(f"{k} {r['real_time_factor']:.1f}x"
                                                               for k, r in res.items()) + "."]
    return "\n\n".join(parts)
