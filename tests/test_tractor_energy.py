"""The undamped tractor keeps its energy: kinetic + gravity + every force element's stored energy, with the
shipped seat and with a 33 kN/m seat spring; what is left is integration error (it shrinks with the step)."""

import numpy as np
import pytest
import exudyn as exu

from mbs import models, solver
from mbs.curves import read_curve
from mbs.models import tractor as T
from mbs.models.tractor import characteristics
from mbs.models.tractor.cabin import rear_static_load_N
from mbs.constants import GRAVITY_M_S2 as G
UNDAMPED = {
    "tyre.damping_factor": 0.0,
    "front_axle.spring_damping_N_s_per_m": 0.0, "front_bushing.damping_factor": 0.0,
    "rear_spring_damper.damping_factor": 0.0, "rear_spring_damper.mount_damping_N_s_per_m": 0.0,
    "panhard_rod.bushing_damping_N_s_per_m": 0.0, "seat.suspension_damping_N_s_per_m": 0.0,
    "seat.cushion_damping_N_s_per_m": 0.0, "solver.spectral_radius_ratio": 1.0,
    "solver.newton_relative_tolerance_ratio": 1e-10,   # energy is only as good as the Newton iterations
}


def inertia_tensor(v):
    # Exudyn's order: J_xx, J_yy, J_zz, J_yz, J_xz, J_xy
    return np.array([[v[0], v[5], v[4]], [v[5], v[1], v[3]], [v[4], v[3], v[2]]])


def joint_group(mbs, body) -> list[int]:
    """``body`` and every body tied to it through joints (the Exudyn objects 'Joint...'), transitively."""
    links = [{int(mbs.GetMarker(k)["bodyNumber"]) for k in o["markerNumbers"]}
             for o in (mbs.GetObject(i) for i in range(mbs.systemData.NumberOfObjects()))
             if o["objectType"].startswith("Joint")]
    group, grown = {int(body)}, True
    while grown:
        grown = False
        for link in links:
            if link & group and not link <= group:
                group |= link
                grown = True
    return sorted(group)


def push(mbs, body, axis: int, speed_m_s: float, velocities) -> float:
    """Start ``body`` at ``speed_m_s`` along global ``axis``, together with every body jointed to it.

    A velocity given to one body of a jointed group violates the joints' velocity constraints; the index-3
    trapezoidal rule (rho_inf = 1) corrects the positions but never the velocities: the relative velocity
    alternates in sign at every step for the whole run and the energy read from the velocities is not that
    of the motion. A common translation of the group satisfies every joint. Returns the kinetic energy put in.
    """
    energy = 0.0
    for b in joint_group(mbs, body):
        obj = mbs.GetObject(b)
        if "nodeNumber" not in obj:
            raise ValueError(f"push: body {obj['name']} ({obj['objectType']}) has no node to move")
        velocities[mbs.GetNodeODE2Index(obj["nodeNumber"]) + axis] = speed_m_s
        energy += 0.5 * float(obj.get("physicsMass", obj.get("mass"))) * speed_m_s ** 2
    return energy


def stiff_seat(stiffness_N_per_m=33e3):
    """Overrides that scale the shipped seat curve to ``stiffness_N_per_m`` about the ride height (stops alike)."""
    p = models.load_params("tractor")
    k0 = float(read_curve(p["seat.suspension_curve"]).slope(0.0)[0])
    return {"seat.suspension_stiffness_factor": stiffness_N_per_m / k0 * p["seat.suspension_stiffness_factor"]}


def energy_drift(overrides=None):
    """Peak-to-peak of the total energy over the energy put in: the undamped tractor started with its body
    thrown up and its cabin pushed sideways."""
    p = models.load_params("tractor", overrides=dict(UNDAMPED, **(overrides or {})))
    m = T.Tractor(p).build()
    mbs = m.mbs
    OV, II = exu.OutputVariableType, exu.itemInterface
    bodies = []
    for name, (b, _) in m.bodies.items():
        obj = mbs.GetObject(b)
        sv = mbs.AddSensor(II.SensorBody(bodyNumber=b, outputVariableType=OV.Velocity, storeInternal=True))
        sp = mbs.AddSensor(II.SensorBody(bodyNumber=b, outputVariableType=OV.Position, storeInternal=True))
        sw = None
        J = None
        if "inertia" in obj:
            sw = mbs.AddSensor(II.SensorBody(bodyNumber=b, outputVariableType=OV.AngularVelocityLocal,
                                             storeInternal=True))
            J = inertia_tensor(obj["inertia"])
        bodies.append((float(obj.get("physicsMass", obj.get("mass"))), sv, sp, sw, J))
    springs = []
    for name, o in ((n, o) for n, objs in m.elements.objects.items() for o in objs):
        obj = mbs.GetObject(o)
        kind = obj["objectType"]
        ov = OV.Distance if kind == "ConnectorSpringDamper" else OV.Displacement
        s1 = mbs.AddSensor(II.SensorObject(objectNumber=o, outputVariableType=ov, storeInternal=True))
        s2 = (mbs.AddSensor(II.SensorObject(objectNumber=o, outputVariableType=OV.Rotation, storeInternal=True))
              if kind == "ConnectorRigidBodySpringDamper" else None)
        springs.append((name, o, obj, s1, s2))
    mbs.Assemble()
    s = T.Tractor(p).solver_settings(end_time_s=4.0)
    solver.solve_static(mbs, s)
    v0 = np.array(mbs.systemData.GetODE2Coordinates_t(configuration=exu.ConfigurationType.Initial))
    # body thrown up, cabin pushed sideways; each with what is jointed to it (front axle and wishbones; seat
    # and driver), or the start is inconsistent (measured: 0.48 % drift with the 33 kN/m seat, docs/tractor.md)
    put_in = (push(mbs, m.bodies["tractor body"][0], 2, 0.15, v0)
              + push(mbs, m.bodies["cabin"][0], 1, 0.05, v0))
    mbs.systemData.SetODE2Coordinates_t(v0, configuration=exu.ConfigurationType.Initial)
    solver.solve_dynamic(mbs, s)

    data = lambda sensor: np.asarray(mbs.GetSensorStoredData(sensor))[:, 1:]  # noqa: E731
    E = 0.0
    for mass, sv, sp, sw, J in bodies:
        v = data(sv)
        E = E + 0.5 * mass * np.sum(v * v, axis=1) + mass * G * data(sp)[:, 2]
        if sw is not None:
            w = data(sw)
            E = E + 0.5 * np.einsum("ti,ij,tj->t", w, J, w)
    curves = characteristics.springs(p)
    preload = {"seat suspension": (p["seat.mass_kg"] + p["driver.mass_kg"]) * G,
               "rear spring-damper": rear_static_load_N(p)}     # levelled units carry a preload
    tyre_elements = {h.object_number: h for h in m.tyres.values()}
    for name, o, obj, s1, s2 in springs:
        x = data(s1)
        group = next((g for g in curves if name.startswith(g)), None)
        if obj["objectType"] == "ConnectorSpringDamper":
            compression = obj["referenceLength"] - x[:, 0]
            if group is None:          # linear strut
                E = E + 0.5 * obj["stiffness"] * compression ** 2
            else:
                E = E + curves[group].energy(compression) + preload.get(group, 0.0) * compression
        elif o in tyre_elements:       # the tyre: its vertical curve integrated over the deflection
            h = tyre_elements[o]
            vert = h.tyre.vertical
            d, _, _ = h.profile.evaluate(h.contact_x(np.zeros(len(x)), x[:, 0]), x[:, 2])
            grid = np.linspace(0.0, float(np.max(d)) * 1.01, 20001)
            work = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(grid) * (vert.spring_force(grid)[1:]
                                                                             + vert.spring_force(grid)[:-1]))])
            E = E + np.interp(np.maximum(d, 0.0), grid, work)
        elif obj["objectType"] == "ConnectorCartesianSpringDamper":
            k = np.asarray(obj["stiffness"], float)
            E = E + 0.5 * np.sum(k * x * x, axis=1)
            if group == "front bushing":
                E = E + curves[group].energy(-x[:, 2])
        else:                          # Panhard rod bushing: translations and torsion about the rod
            k = np.diag(obj["stiffness"])
            r = data(s2)
            E = E + 0.5 * np.sum(k[:3] * x * x, axis=1) + 0.5 * k[4] * r[:, 1] ** 2
    # The trapezoidal rule (rho_inf = 1) keeps the energy of the linear parts exactly, but the modes above
    # the Nyquist frequency (0.01 kg dummy bodies on 1e6 N/m mounts: 1.6 kHz at h = 1 ms) alternate sign
    # every step and their sampled energy with them: the energy is read as the mean of two steps.
    E2 = 0.5 * (E[1:] + E[:-1])
    return np.ptp(E2) / put_in


@pytest.mark.parametrize("seat", ["shipped seat", "33 kN/m seat"])
def test_undamped_tractor_conserves_energy(seat):
    over = {} if seat == "shipped seat" else stiff_seat()
    assert energy_drift(over) < 3e-3


def test_energy_error_is_integration_error():
    """What is left must shrink with the step (the trapezoidal rule is second order; at least first order is
    asked for, the kinks of the curves and the cushion's lift-off cost some). An energy term missing from the
    model or from this bookkeeping does not shrink: 0.564 / 0.483 % at 2 / 1 ms with the inconsistent start."""
    over = stiff_seat()
    coarse = energy_drift(dict(over, **{"solver.time_step_s": 2e-3}))
    fine = energy_drift(dict(over, **{"solver.time_step_s": 1e-3}))
    assert fine < 0.5 * coarse, (coarse, fine)
