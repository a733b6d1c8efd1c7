"""The seat guide (the tractor's prismatic joint between cabin and seat, and the driver's on the seat) does
no work, and a push of the cabin must move what is jointed to it: a free cabin carrying seat and driver on
their guides and springs, no gravity, undamped, built through the tractor's own joint code."""

import numpy as np
import exudyn as exu
from exudyn.itemInterface import SensorBody, SensorObject
from exudyn.rigidBodyUtilities import AngularVelocity2EulerParameters_t

from mbs import force_elements as fe
from mbs.bodies import part
from mbs.models.tractor.assembly import Assembly
from test_tractor_energy import push

OV = exu.OutputVariableType
NO_GRAVITY = (0.0, 0.0, 0.0)
H_S = 1e-3
K_SEAT, K_CUSHION = 33e3, 40e3
FLOOR, SEAT, DRIVER = [0.3, 0.0, 1.5], [0.3, 0.0, 1.85], [0.3, 0.0, 2.15]


def cab_with_seat():
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    asm = Assembly(mbs, mbs.AddObject(exu.itemInterface.ObjectGround()))
    asm.body("cabin", [part(1000.0, [500.0, 800.0, 600.0], [0.0, 0.0, 1.5])], gravity=NO_GRAVITY)
    asm.body("seat", [part(20.0, [0.4, 0.4, 0.4], SEAT)], gravity=NO_GRAVITY)
    asm.body("driver", [part(65.5, [4.0, 4.0, 2.0], DRIVER)], gravity=NO_GRAVITY)
    joints = [asm.joint("seat guide", "cabin", "seat", SEAT, axis=(0.0, 0.0, 1.0), kind="prismatic"),
              asm.joint("driver on cushion", "seat", "driver", DRIVER, axis=(0.0, 0.0, 1.0), kind="prismatic")]
    springs = [fe.linear_strut(mbs, asm.elements, name, [asm.marker(a, pa), asm.marker(b, pb)], pb[2] - pa[2], k, 0.0)
               for name, a, pa, b, pb, k in (("seat suspension", "cabin", FLOOR, "seat", SEAT, K_SEAT),
                                             ("seat cushion", "seat", SEAT, "driver", DRIVER, K_CUSHION))]
    add = lambda s: mbs.AddSensor(s)  # noqa: E731
    sensors = {name: (add(SensorBody(bodyNumber=b, outputVariableType=OV.Velocity, storeInternal=True)),
                      add(SensorBody(bodyNumber=b, outputVariableType=OV.AngularVelocityLocal, storeInternal=True)),
                      add(SensorBody(bodyNumber=b, outputVariableType=OV.RotationMatrix, storeInternal=True)))
               for name, (b, _) in asm.bodies.items()}
    lengths = [add(SensorObject(objectNumber=s, outputVariableType=OV.Distance, storeInternal=True)) for s in springs]
    guide = {ov: add(SensorObject(objectNumber=joints[0], outputVariableType=getattr(OV, ov), storeInternal=True))
             for ov in ("ForceLocal", "DisplacementLocal", "VelocityLocal")}
    mbs.Assemble()
    return mbs, asm, joints, sensors, lengths, guide


def simulate(mbs, v0, end_s=2.0):
    mbs.systemData.SetODE2Coordinates_t(v0, configuration=exu.ConfigurationType.Initial)
    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = int(round(end_s / H_S))
    s.timeIntegration.endTime = end_s
    s.timeIntegration.generalizedAlpha.spectralRadius = 1.0     # no numerical damping: energy is kept
    s.timeIntegration.newton.relativeTolerance = 1e-10
    s.timeIntegration.newton.absoluteTolerance = 1e-8
    s.timeIntegration.adaptiveStep = False                     # one step size, or an error
    s.timeIntegration.verboseMode = 0
    s.solution.file.write = False
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    mbs.SolveDynamic(s)


def data(mbs, sensor):
    return np.asarray(mbs.GetSensorStoredData(sensor))[:, 1:]


def energy(mbs, asm, sensors, lengths):
    E = 0.0
    for name, (sv, sw, _) in sensors.items():
        obj = mbs.GetObject(asm.bodies[name][0])
        v, w = data(mbs, sv), data(mbs, sw)
        J = np.diag(obj["inertia"][:3])        # the parts are principal, the products are zero
        E = E + 0.5 * obj["mass"] * np.sum(v * v, axis=1) + 0.5 * np.einsum("ti,ij,tj->t", w, J, w)
    for s, k, L0 in zip(lengths, (K_SEAT, K_CUSHION), (SEAT[2] - FLOOR[2], DRIVER[2] - SEAT[2])):
        E = E + 0.5 * k * (data(mbs, s)[:, 0] - L0) ** 2
    return E


def test_seat_guide_reactions_do_no_work():
    """Cabin rolling, pitching and yawing, seat and driver bouncing on their guides. Were the guide's lateral
    reaction applied at the cabin's guide point instead of the seat's (the constraint Jacobian without the
    cabin's rotation times the seat's travel), the reactions would do the work W = int w_cabin . (r x F) dt,
    which the run also measures: the energy must stay constant far inside it."""
    mbs, asm, joints, sensors, lengths, guide = cab_with_seat()
    w = np.array([2.0, 0.5, 0.3])                      # rad/s, about the cabin's centre of mass
    centre = asm.bodies["cabin"][1]
    v0 = np.zeros(mbs.systemData.ODE2Size())
    for name, point, travel in (("cabin", centre, 0.0), ("seat", SEAT, 2.0), ("driver", DRIVER, 2.0)):
        i = mbs.GetNodeODE2Index(mbs.GetObject(asm.bodies[name][0])["nodeNumber"])
        v0[i:i + 3] = np.cross(w, np.asarray(point) - centre) + [0.0, 0.0, travel]
        v0[i + 3:i + 7] = AngularVelocity2EulerParameters_t(w, [1.0, 0.0, 0.0, 0.0])
    simulate(mbs, v0)
    E = energy(mbs, asm, sensors, lengths)

    A = data(mbs, sensors["cabin"][2]).reshape(-1, 3, 3)
    w_cabin = np.einsum("tij,tj->ti", A, data(mbs, sensors["cabin"][1]))
    frame = np.asarray(mbs.GetMarker(mbs.GetObject(joints[0])["markerNumbers"][0])["localHT"])[:3, :3]
    to_global = lambda x: np.einsum("tij,jk,tk->ti", A, frame, x)  # noqa: E731  (joint frame of marker 0)
    F, r = to_global(data(mbs, guide["ForceLocal"])), to_global(data(mbs, guide["DisplacementLocal"]))
    assert np.ptp(r[:, 2]) > 0.05                   # the seat travels on its guide while the cabin turns
    P = np.einsum("ti,ti->t", w_cabin, np.cross(r, F))
    W_missing_term = np.concatenate([[0.0], np.cumsum(0.5 * (P[1:] + P[:-1]) * H_S)])
    # trapezoidal rule, error of order (h omega)^2 on the 40 rad/s seat: 1e-5 of the energy measured
    assert np.ptp(E) < 1e-4 * E[0], np.ptp(E) / E[0]
    assert np.ptp(E) < 0.02 * np.ptp(W_missing_term), (np.ptp(E), np.ptp(W_missing_term))


def test_a_push_moves_what_is_jointed_to_the_pushed_body():
    """The energy test pushes the cabin sideways. Pushed alone, the cabin leaves seat and driver behind: the
    guide's velocity constraint is violated, and at rho_inf = 1 the relative velocity then flips sign at every
    step for the whole run (the positions are corrected, the velocities never). ``push`` moves the group."""
    results = {}
    for how in ("cabin alone", "push"):
        mbs, asm, joints, sensors, lengths, guide = cab_with_seat()
        v0 = np.zeros(mbs.systemData.ODE2Size())
        cabin = asm.bodies["cabin"][0]
        if how == "push":
            put_in = push(mbs, cabin, 1, 0.05, v0)
        else:
            v0[mbs.GetNodeODE2Index(mbs.GetObject(cabin)["nodeNumber"]) + 1] = 0.05
            put_in = 0.5 * 1000.0 * 0.05 ** 2
        simulate(mbs, v0, end_s=0.5)
        relative = data(mbs, guide["VelocityLocal"])[:, 1:]          # the two constrained directions
        results[how] = (np.max(np.abs(relative[-10:])), np.ptp(energy(mbs, asm, sensors, lengths)) / put_in, put_in)
    assert np.isclose(results["push"][2], 0.5 * (1000.0 + 20.0 + 65.5) * 0.05 ** 2, rtol=1e-12)
    assert results["push"][0] < 1e-9 and results["push"][1] < 1e-9
    assert results["cabin alone"][0] > 0.9 * 0.05    # still flipping by the full push after 500 steps
