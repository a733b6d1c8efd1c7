"""Report section: the tractor with a rigid against a flexible (FE, Craig-Bampton, floating-frame) body.

Modal tables side by side, mode-count convergence, the bump run at the four mounts overlaid with the
validation module's metrics between the two, a one-sided tank mass (the paper's suspected cause of its
left-right difference), the ISO 5008 rough-track spectra, and a conclusion written from the numbers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs.report import style
from mbs.report.tractor_studies import MOUNT_LABELS
from mbs.studies import tractor_flexible as S
from mbs.studies import validation_case as V

CHANNEL_LABELS = {**{f"body_{k}": f"body at {v}" for k, v in MOUNT_LABELS.items()},
                  **{f"cabin_{k}": f"cabin at {v}" for k, v in MOUNT_LABELS.items()},
                  "cabin_floor": "cabin floor", "seat": "seat"}


def studies(quick: bool, overrides: dict | None = None) -> dict:
    """The stored runs this section draws: {key: Study}."""
    return {"flexible": S.study(quick, overrides)}


def _modes(r, f_max=30.0):
    return [m for m in r["modes"] if m["frequency_hz"] <= f_max]


def modal_section(out, res) -> tuple[str, dict]:
    rig, twin, flex = (res[k] for k in ("modal-rigid", "modal-rigid-twin", "modal-flexible"))
    cab = res.get("modal-flexible-cabin")
    a, b, c = _modes(rig), _modes(twin), _modes(flex)
    d = _modes(cab) if cab else []
    rows = []
    for i in range(max(len(a), len(b), len(c))):
        def g(lst, key):
            return lst[i][key] if i < len(lst) else None
        fb, fc, fd = g(b, "frequency_hz"), g(c, "frequency_hz"), g(d, "frequency_hz")
        row = [i + 1, g(a, "frequency_hz"), fb, fc, None if fb is None or fc is None else 100 * (fc / fb - 1),
               None if g(b, "damping_ratio") is None else 100 * g(b, "damping_ratio"),
               None if g(c, "damping_ratio") is None else 100 * g(c, "damping_ratio"), g(c, "description")]
        if cab:
            row += [fd, None if fb is None or fd is None else 100 * (fd / fb - 1), g(d, "description")]
        rows.append(row)
    header = ["#", "rigid (calibrated) f [Hz]", "rigid twin f [Hz]", "flexible body f [Hz]", "flexible body vs twin [%]",
              "twin damping [%]", "flexible body damping [%]", "mode shape (flexible body)"]
    if cab:
        header += ["flexible cabin f [Hz]", "flexible cabin vs twin [%]", "mode shape (flexible cabin)"]
    style.write_csv(out / "tractor_flexible_modes.csv", header, rows)
    elastic = [m for m in flex["modes"] if m["frequency_hz"] > 30.0]
    erows = [[m["frequency_hz"], 100 * m["damping_ratio"], 100 * m["elastic_share"], m["description"]] for m in elastic]
    text = (f"Degrees of freedom: rigid {rig['dof']}, flexible {flex['dof']}; redundant constraints "
            f"{flex['redundant_constraints']}.\n\n" + style.markdown_table(header, rows)
            + "\n\nSystem modes of the flexible tractor above 30 Hz (elastic share: the modal coordinates' part of "
              "the kinetic energy; the rest is frame motion of the body, mostly of the rear wheels on the axle):\n\n"
            + style.markdown_table(["f [Hz]", "damping [%]", "elastic share [%]", "mode shape"], erows))
    dev = [r for r in rows if r[4] is not None]
    worst = max(dev, key=lambda r: abs(r[4])) if dev else [None] * 8
    cdev = [r for r in rows if cab and r[9] is not None]
    cworst = max(cdev, key=lambda r: abs(r[9])) if cdev else None
    return text, {"max_mode_change_pct": worst[4] or 0.0, "max_mode_shape": worst[7],
                  "cabin_max_mode_change_pct": cworst and cworst[9], "cabin_max_mode_shape": cworst and cworst[10],
                  "first_elastic_Hz": elastic[0]["frequency_hz"] if elastic else None}


def overlay_figure(out, twin, flex, extra=None) -> str:
    t = np.asarray(twin["time_s"])
    k = int(np.argmax(np.abs(twin["cabin_rear_spring_damper_left_az_m_s2"])))
    lo, hi = t[k] - 1.5, t[k] + 2.5                 # around the largest cabin peak (the big bump)
    sel = (t >= lo) & (t <= hi)
    fig, axes = style.figure(4, 2, height_in=8.5, sharex=True)
    for row, mount in enumerate(MOUNT_LABELS):
        for col, side in enumerate(("body", "cabin")):
            ax = axes[row, col]
            key = f"{side}_{mount}_az_m_s2"
            ax.plot(t[sel], np.asarray(twin[key])[sel], "k-", lw=1.0, label="rigid twin")
            ax.plot(np.asarray(flex["time_s"])[sel], np.asarray(flex[key])[sel], "r--", lw=1.0, label="flexible")
            if extra is not None:
                ax.plot(np.asarray(extra[1]["time_s"])[sel], np.asarray(extra[1][key])[sel], "b:", lw=1.0,
                        label=extra[0])
            ax.set_title(CHANNEL_LABELS[f"{side}_{mount}"], fontsize=9)
            ax.set_ylabel("$a_z$ [m/s$^2$]")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Bump track: rigid twin against flexible body, at the four mounts")
    style.save(fig, out, "tractor_flexible_bump")
    return "![rigid against flexible, bump track](tractor_flexible_bump.png)"


# the upper end of ISO 2631-1's whole-body range: a flexible structure's raw peak can be a burst above it (the FE
# cabin's floor: 18.9-20.9 m/s2 over steps of 0.5-2 ms), which the time step does not converge; below it the peak
# does (17.79-17.80 m/s2 over 1-2 ms; docs/flexible_cabin.md)
PEAK_BAND_HZ = 80.0


def peak_below_band(t, x, band_hz: float = PEAK_BAND_HZ) -> float:
    """The peak of ``x`` after a zero-phase 4th-order Butterworth low-pass at ``band_hz``."""
    from validation.processing import ProcessingChain
    return float(np.max(np.abs(ProcessingChain(lowpass_hz=band_hz).apply(np.asarray(t), np.asarray(x))[1])))


def metrics_table(out, twin, flex, stem="tractor_flexible_bump_metrics", label="flexible") -> tuple[str, list]:
    from validation.metrics import compare
    t = np.asarray(twin["time_s"])
    rows = []
    for ch, name in CHANNEL_LABELS.items():
        a, b = np.asarray(twin[f"{ch}_az_m_s2"]), np.asarray(flex[f"{ch}_az_m_s2"])
        m = compare(t, a, b)
        pa, pb = peak_below_band(t, a), peak_below_band(t, b)
        rows.append([name, twin["peak_m_s2"][ch], flex["peak_m_s2"][ch],
                     100 * (flex["peak_m_s2"][ch] / twin["peak_m_s2"][ch] - 1), 100 * m["r"],
                     m["peak_correlation_pct"], m["frequency_correlation_pct"], m["sprague_geers"]["c"],
                     m["iso18571"]["rating"], m["iso18571"]["grade"], 100 * (pb / pa - 1)])
    header = ["channel", "twin peak [m/s2]", f"{label} peak [m/s2]", "peak change [%]", "R [%]",
              "peak correlation [%]", "frequency correlation [%]", "Sprague-Geers C", "ISO/TS 18571 rating",
              "grade", f"peak change below {PEAK_BAND_HZ:g} Hz [%]"]
    style.write_csv(out / f"{stem}.csv", header, rows)
    return (style.markdown_table(header, rows)
            + f"\n\nThe rigid twin plays the 'measured' curve in the validation module's metrics "
              f"(validation/metrics.py): they measure how far the {label} model moves the answer."), rows


def asymmetry_table(out, res) -> tuple[str, dict]:
    """Right against left peak at the front bushings, raw and after the validation case's low-pass (where
    the paper compares its curves): a one-sided effect in the raw peaks can sit in the high-frequency part."""
    from validation import cases as VC
    vc = VC.load(S.settings()["validation.case"])
    chain = V.chain_for(vc)
    side = next(k for k in res if k.startswith("bump-flexible-tanks-"))
    where = side.rsplit("-", 1)[1]
    runs_ = [("rigid (calibrated)", res["bump-rigid"]), ("rigid twin", res["bump-rigid-twin"]),
             ("flexible", res["bump-flexible"]), (f"flexible, tanks {where}", res[side]),
             (f"rigid twin, tanks {where}", res[f"bump-rigid-twin-tanks-{where}"])]
    rows, stat = [], {}
    for label, r in runs_:
        t = np.asarray(r["time_s"])

        def peak(ch, filtered):
            x = np.asarray(r[f"{ch}_az_m_s2"])
            return float(np.max(np.abs(chain.apply(t, x)[1] if filtered else x)))

        row = [label]
        for filtered in (False, True):
            bl, br = peak("body_front_bushing_left", filtered), peak("body_front_bushing_right", filtered)
            cl, cr = peak("cabin_front_bushing_left", filtered), peak("cabin_front_bushing_right", filtered)
            row += [bl, br, 100 * (br / bl - 1), 100 * (cr / cl - 1)]
            stat[(label, filtered)] = 100 * (br / bl - 1)
        rows.append(row)
    lp = f"{vc.lowpass_hz:g} Hz low-pass"
    header = ["model", "body, left bushing peak [m/s2]", "body, right [m/s2]", "body right vs left [%]",
              "cabin right vs left [%]", f"body, left ({lp}) [m/s2]", f"body, right ({lp}) [m/s2]",
              f"body right vs left ({lp}) [%]", f"cabin right vs left ({lp}) [%]"]
    style.write_csv(out / "tractor_flexible_asymmetry.csv", header, rows)
    labels = [x[0] for x in runs_]
    return style.markdown_table(header, rows), {
        "lowpass": lp, "twin": (stat[(labels[1], False)], stat[(labels[1], True)]),
        "flexible": (stat[(labels[2], False)], stat[(labels[2], True)]),
        "tanks": (stat[(labels[3], False)], stat[(labels[3], True)]),
        "twin_tanks": (stat[(labels[4], False)], stat[(labels[4], True)])}


def convergence_table(out, res, overrides=None) -> str:
    keys = {int(k.rsplit("-", 1)[1]): k.split("-", 1)[1] for k in res
            if k.startswith("bump-flexible-modes-") and "same_as" not in res[k]}   # the default's count: 'flexible'
    if not keys:
        return "(`--quick`: no convergence study.)"
    keys[S.default_modes_count(overrides)] = "flexible"          # the section's main flexible runs
    rows = []
    for n in sorted(keys):
        b, m = res[f"bump-{keys[n]}"], res[f"modal-{keys[n]}"]
        el = [x["frequency_hz"] for x in m["modes"] if x["frequency_hz"] > 30.0][:3]
        label = f"{n} (default)" if keys[n] == "flexible" else n      # the count the body's criterion keeps
        rows.append([label, *el, *(b["peak_m_s2"][k] for k in ("cabin_front_bushing_left", "cabin_rear_spring_damper_left",
                                                           "cabin_floor", "seat")), b["real_time_factor"]])
    header = ["fixed-interface modes", "system mode 1 > 30 Hz [Hz]", "mode 2 [Hz]", "mode 3 [Hz]",
              "cabin, left bushing peak [m/s2]", "cabin, left spring-damper peak [m/s2]", "cabin floor peak [m/s2]",
              "seat peak [m/s2]", "real-time factor"]
    style.write_csv(out / "tractor_flexible_convergence.csv", header, rows)
    return style.markdown_table(header, rows)


def validation_stat(res) -> dict:
    """Largest change of R (percentage points) from elasticity (twin -> flexible) and inertia (rigid -> twin)."""
    rig, twin, flex = (res[f"validation-{k}"]["whole"] for k in ("rigid", "rigid-twin", "flexible"))
    return {"elastic": max(abs(100 * (flex[c]["r"] - twin[c]["r"])) for c in rig),
            "inertia": max(abs(100 * (twin[c]["r"] - rig[c]["r"])) for c in rig)}


def validation_table(out, res) -> str:
    runs_ = [("rigid", res["validation-rigid"]), ("body twin", res["validation-rigid-twin"]),
             ("flexible body", res["validation-flexible"])]
    rows = []
    for ch in runs_[0][1]["whole"]:
        for metric, scale in (("r", 100.0), ("peak_correlation_pct", 1.0), ("frequency_correlation_pct", 1.0),
                              ("iso18571", 1.0)):
            rows.append([ch, {"r": "R [%]", "peak_correlation_pct": "peak correlation [%]",
                              "frequency_correlation_pct": "frequency correlation [%]",
                              "iso18571": "ISO/TS 18571 rating"}[metric]]
                        + [None if r["whole"][ch][metric] is None else scale * r["whole"][ch][metric] for _, r in runs_])
    header = ["channel", "metric"] + [label for label, _ in runs_]
    style.write_csv(out / "tractor_flexible_validation.csv", header, rows)
    return (f"The validation case's whole record against `{runs_[0][1]['measured']}` (**synthetic**: made from the "
            "rigid model with other parameters, so it cannot favour elasticity; replace it with measured curves). "
            "'rigid': the calibrated model as validated; 'body twin': its body replaced by the FE structure's rigid "
            "twin (the FE inertias); 'flexible body': by the flexible body. The cabin is the calibrated rigid one "
            "in all three, so twin against flexible is elasticity alone, rigid against twin the inertia:\n\n"
            + style.markdown_table(header, rows))


def spectra_figure(out, twin, flex) -> tuple[str, dict]:
    nominal = np.asarray(twin["band_nominal_Hz"])
    fig, axes = style.figure(2, 2, height_in=5.5, sharex=True)
    chans = [("body_front_bushing_right", "body at right front bushing"),
             ("body_rear_spring_damper_left", "body at left spring-damper"),
             ("cabin_floor", "cabin floor"), ("seat", "seat")]
    for ax, (ch, label) in zip(axes.flat, chans):
        ax.plot(nominal, twin[f"{ch}_band_level_dB"], "k.-", label="rigid twin")
        ax.plot(nominal, flex[f"{ch}_band_level_dB"], "r.--", label="flexible")
        ax.set_title(label, fontsize=9)
        ax.set_ylabel("level [dB re 1e-6 m/s$^2$]")
        style.band_axis(ax, nominal)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("ISO 5008 rough track: unweighted one-third-octave spectra")
    style.save(fig, out, "tractor_flexible_iso5008")
    diff = {ch: np.asarray(flex[f"{ch}_band_level_dB"]) - np.asarray(twin[f"{ch}_band_level_dB"])
            for ch, _ in chans}
    return "![ISO 5008 spectra, rigid twin against flexible](tractor_flexible_iso5008.png)", {
        "nominal": nominal, "diff": diff,
        "aw": (twin["seat_Wk"]["aw_m_s2"], flex["seat_Wk"]["aw_m_s2"])}


def section(out: Path, quick: bool, results: dict, overrides: dict | None = None) -> str:
    res = results["flexible"]
    body = res["structure"]["body"]
    J, Jr = body["inertia_kg_m2"], body["rigid_inertia_kg_m2"]
    parts = [f"The tractor body as a Craig-Bampton reduced FE body in Exudyn's floating frame of reference "
             f"(`--set body=flexible`; docs/flexible_body.md): {body['n_nodes']} nodes, "
             f"{body['n_coordinates']} reduced coordinates. It is compared with its **rigid twin** "
             "(`--set body=rigid-twin`): a rigid body with the FE structure's mass, centre of mass and full "
             "inertia tensor, the flexible body made infinitely stiff, so that what differs is elasticity alone; "
             "the cabin likewise (`cabin=rigid-twin` against `cabin=flexible`, docs/flexible_cabin.md). The FE "
             f"body's inertias roll {J[0]:.0f}, pitch {J[1]:.0f}, yaw {J[2]:.0f} kg m2 differ from the calibrated "
             f"rigid body's {Jr[0]:.0f}, {Jr[1]:.0f}, {Jr[2]:.0f} (docs/flexible_body.md), hence the "
             "'rigid (calibrated)' column."]
    if "cabin" in res["structure"]:
        c = res["structure"]["cabin"]
        parts[-1] += (f" The FE cabin: {c['n_nodes']} nodes, {c['n_coordinates']} reduced coordinates, inertias "
                      f"{c['inertia_kg_m2'][0]:.0f}, {c['inertia_kg_m2'][1]:.0f}, {c['inertia_kg_m2'][2]:.0f} kg m2 "
                      f"(rigid cabin: {c['rigid_inertia_kg_m2'][0]:.0f}, {c['rigid_inertia_kg_m2'][1]:.0f}, "
                      f"{c['rigid_inertia_kg_m2'][2]:.0f}).")
    modal_text, mstat = modal_section(out, res)
    parts += ["### Modes: rigid, rigid twin and flexible", modal_text]
    parts += ["### Convergence with the number of fixed-interface modes", convergence_table(out, res, overrides)]
    twin, flex = res["bump-rigid-twin"], res["bump-flexible"]
    side = next((k for k in res if k.startswith("bump-flexible-tanks-")), None)
    parts += ["### Bump track at the four mounts",
              f"{twin['road']}; {twin['speed_km_h']:g} km/h. Real-time factors of these runs: rigid twin "
              f"{twin['real_time_factor']:.1f}, flexible {flex['real_time_factor']:.1f} (run in parallel with the "
              "other cases; bench/flexible_body.py measures them alone).",
              overlay_figure(out, twin, flex, side and (f"flexible, tanks {side.rsplit('-', 1)[1]}", res[side]))]
    mtext, mrows = metrics_table(out, twin, flex)
    parts += [mtext]
    rtf = (twin["real_time_factor"], flex["real_time_factor"])
    cabin_rows = both_rows = None
    if "bump-flexible-cabin" in res:
        ctext, cabin_rows = metrics_table(out, twin, res["bump-flexible-cabin"], "tractor_flexible_cabin_bump_metrics",
                                          "flexible cabin")
        btext, both_rows = metrics_table(out, twin, res["bump-flexible-both"], "tractor_flexible_both_bump_metrics",
                                         "flexible body and cabin")
        parts += ["### Bump track with a flexible cabin (`--set cabin=flexible`, docs/flexible_cabin.md)",
                  "The cabin alone flexible:", ctext, "Body and cabin flexible:", btext,
                  f"Real-time factors: flexible cabin {res['bump-flexible-cabin']['real_time_factor']:.1f}, both "
                  f"{res['bump-flexible-both']['real_time_factor']:.1f}."]
    if quick:
        return "\n\n".join(parts + ["(`--quick`: the first 12 s of the bump track; the one-sided tank mass, the "
                                      "ISO 5008 spectra and the conclusion are in the full report.)"])
    atext, astat = asymmetry_table(out, res)
    parts += ["### Left-right asymmetry: a one-sided tank mass", atext,
              "The paper measured clearly smaller amplitudes at the right front bushing than at the left and "
              "suspected the fuel tank near it; its rigid model, like this one, answers almost the same on "
              "both sides."]
    parts += ["### Against the measured curves", validation_table(out, res)]
    stext, sstat = spectra_figure(out, res["iso5008-rigid-twin"], res["iso5008-flexible"])
    parts += ["### ISO 5008 rough track", stext,
              f"Seat a_w (Wk): rigid twin {sstat['aw'][0]:.3f} m/s2, flexible {sstat['aw'][1]:.3f} m/s2 "
              f"({100 * (sstat['aw'][1] / sstat['aw'][0] - 1):+.1f} %)."]
    text = conclusion(mstat, mrows, astat, sstat, rtf)
    vs = validation_stat(res)
    text += (f"\n- **Against the measured curves** (synthetic here): the flexible body moves R by at most "
             f"{vs['elastic']:.1f} points from its rigid twin, while the twin's inertias move it by up to "
             f"{vs['inertia']:.1f} points from the calibrated rigid body: the body's mass properties matter more "
             "than its elasticity for this comparison." if vs["elastic"] < vs["inertia"] else
             f"\n- **Against the measured curves** (synthetic here): the flexible body moves R by up to "
             f"{vs['elastic']:.1f} points from its rigid twin, more than the inertias do ({vs['inertia']:.1f}).")
    if cabin_rows is not None:
        text += "\n" + cabin_conclusion(mstat, cabin_rows, both_rows, res)
    parts += ["### Where flexibility matters", text]
    return "\n\n".join(parts)


def asymmetry_bullet(a) -> str:
    raw = (f"- **Left-right difference** at the front bushings on the body (right against left peak, where the paper "
           f"measured, its Figures 9 and 10): rigid twin {a['twin'][0]:+.1f} %, flexible body {a['flexible'][0]:+.1f} %; "
           f"with the tanks on the right: rigid twin {a['twin_tanks'][0]:+.1f} %, flexible {a['tanks'][0]:+.1f} %; "
           f"after the validation case's {a['lowpass']}: {a['twin'][1]:+.1f}, {a['flexible'][1]:+.1f}, "
           f"{a['twin_tanks'][1]:+.1f} and {a['tanks'][1]:+.1f} %. ")
    if a["tanks"][0] < -5 and abs(a["tanks"][1]) < 0.5 * abs(a["tanks"][0]):
        raw += ("The flexible body, more so with the one-sided tank, gives the paper's sign (smaller peaks on the "
                "right), but in the short bursts of its elastic response, which the low-pass removes; in the band the "
                "paper's curves are compared in, neither elasticity nor the tank's mass makes the difference the paper "
                "measured (it gives no number; its Figure 10 shows clearly smaller amplitudes on the right).")
    elif a["tanks"][1] < -5:
        raw += "The one-sided tank on the flexible body gives the paper's sign (smaller amplitudes on the right) in its band."
    else:
        raw += "Neither elasticity nor the tank's mass gives the paper's clearly smaller amplitudes on the right."
    return raw + " The paper's other suspect, the fuel sloshing as a damper, is not modelled."


def cabin_conclusion(mstat, cabin_rows, both_rows, res) -> str:
    by, bb = {r[0]: r for r in cabin_rows}, {r[0]: r for r in both_rows}
    cab = [r[3] for r in cabin_rows if r[0].startswith("cabin at")]
    out = [f"- **Flexible cabin**: its modes on the mounts move by up to {mstat['cabin_max_mode_change_pct']:+.1f} % "
           f"(the '{mstat['cabin_max_mode_shape']}' mode); on the bump track the cabin peaks at the mounts change by "
           f"{min(cab):+.1f} to {max(cab):+.1f} %, the cabin floor by {by['cabin floor'][3]:+.1f} % and the seat by "
           f"{by['seat'][3]:+.1f} % (body and cabin flexible: floor {bb['cabin floor'][3]:+.1f} %, seat "
           f"{bb['seat'][3]:+.1f} %). Below {PEAK_BAND_HZ:g} Hz, the top of ISO 2631-1's whole-body range, the "
           f"cabin floor's peak changes by {by['cabin floor'][10]:+.1f} % ({bb['cabin floor'][10]:+.1f} % with both "
           "flexible): the raw floor peak is a burst of the FE cabin's higher modes, which the time step does not "
           "converge (docs/flexible_cabin.md, 'Time step')."]
    if "iso5008-flexible-cabin" in res:
        tw, fc = res["iso5008-rigid-twin"]["seat_Wk"]["aw_m_s2"], res["iso5008-flexible-cabin"]["seat_Wk"]["aw_m_s2"]
        out.append(f"- **Flexible cabin on the ISO 5008 rough track**: seat a_w {fc:.3f} against {tw:.3f} m/s2 "
                   f"({100 * (fc / tw - 1):+.1f} %).")
    return "\n".join(out)


def verdict(seat_peak_pct, sstat, rtf) -> str:
    aw = 100 * (sstat["aw"][1] / sstat["aw"][0] - 1)
    cost = f"and costs {rtf[0] / rtf[1]:.1f} x the computing time of the rigid twin"
    if abs(aw) < 3 and abs(seat_peak_pct) < 3:
        return ("- **Verdict**: for ride comfort (seat a_w, seat peaks) the rigid twin (a rigid body with the FE "
                f"body's mass properties) is enough here (a_w {aw:+.1f} %, bump peak {seat_peak_pct:+.1f} %); the flexible body matters for the "
                f"body's own vibration in the upper bands and the loads at the mounts, {cost}.")
    return (f"- **Verdict**: the flexible body changes the seat's comfort values (a_w {aw:+.1f} %, bump peak "
            f"{seat_peak_pct:+.1f} %): use it for comfort studies of this tractor, {cost}.")


def conclusion(mstat, mrows, astat, sstat, rtf) -> str:
    by = {r[0]: r for r in mrows}
    seat = by["seat"][3]
    floor = by["cabin floor"][3]
    body_peaks = [r[3] for r in mrows if r[0].startswith("body at")]
    cab_peaks = [r[3] for r in mrows if r[0].startswith("cabin at")]
    nominal, diff = sstat["nominal"], sstat["diff"]
    hi = nominal >= 25
    lo = nominal <= 20
    body_hi = max(float(np.max(np.abs(diff[ch][hi]))) for ch in ("body_front_bushing_right", "body_rear_spring_damper_left"))
    seat_lo = float(np.max(np.abs(diff["seat"][lo])))
    first = mstat["first_elastic_Hz"]
    return "\n".join([
        f"- **Ride modes (below 30 Hz)**: the flexible body moves them by at most {mstat['max_mode_change_pct']:+.1f} % "
        f"from the rigid twin, the most the '{mstat['max_mode_shape']}' mode (the body's compliance at the mounts "
        "adds to the cab mounts'). The first system mode with body deformation is at "
        f"{first:.1f} Hz" + (", far above the cab mounts' 1-20 Hz." if first and first > 30 else "."),
        f"- **Bump track**: body peaks at the mounts change by {min(body_peaks):+.1f} to {max(body_peaks):+.1f} %, "
        f"cabin peaks by {min(cab_peaks):+.1f} to {max(cab_peaks):+.1f} %, cabin floor {floor:+.1f} %, seat "
        f"{seat:+.1f} %. R between the two runs is {min(r[4] for r in mrows):.1f} % or more. The largest body changes "
        "are short bursts of the body's elastic response when the cab's rear spring-dampers reach their stops "
        "(the low-passed peaks in the left-right table).",
        asymmetry_bullet(astat),
        f"- **ISO 5008 spectra**: up to {body_hi:.1f} dB difference in the body's bands from 25 Hz up, "
        f"{seat_lo:.1f} dB at most at the seat up to 20 Hz; seat a_w changes by "
        f"{100 * (sstat['aw'][1] / sstat['aw'][0] - 1):+.1f} %.",
        verdict(seat, sstat, rtf),
    ])
