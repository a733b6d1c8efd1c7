"""Flexible tractor body (mbs.flexible, mbs.models.tractor.flexible_body): the reduced model against the full
FE model (scipy), mass properties against the rigid body, Exudyn's floating-frame object, parameter file.

Tolerances (stated where used):
- reduced vs full eigenfrequencies: 1 % for the modes below half the highest kept fixed-interface
  frequency (the usual validity range of a Craig-Bampton model); fixed-interface case 1e-6 (exact in theory);
- static deflection: loads at interfaces 1e-6 (exact in theory), self-weight at interior points 2 % (16 modes);
- mass and centre of mass (x, z) against the rigid body's 1e-9 (solved exactly by the calibration); lateral
  offset 0.5 % of the half track (the Panhard rod lug on the right is not balanced);
- free fall in Exudyn: acceleration g within 1e-6, modal coordinates below 1e-9.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from mbs import models, params as P
from mbs.errors import InputError
from mbs.flexible import FlexibleBody, checks
from mbs.flexible.mesh import Box, Material, assemble, voxel_mesh
from mbs.flexible.reduction import Interface, centred_weights, craig_bampton, rigid_body_modes
from mbs.models.tractor import flexible_body as FB

REAR = ["rear wheel left", "rear wheel right"]


@pytest.fixture(scope="module")
def p():
    return models.load_params("tractor")


@pytest.fixture(scope="module")
def body(p):
    return FB.build(p)


# The reduced-against-full checks test the reduction (interfaces, Craig-Bampton basis, virtual nodes), not
# the mesh: they run on a coarser mesh of the same structure (35 000 coordinates, as the default had before
# the mesh study), whose full model factorises in a few seconds. Mesh convergence: bench/flexible_mesh_study.py.
# They keep the reduction of the earlier default (12 modes exactly, rear wheels on 6-master interfaces), whose
# clamped and static cases need the rear axle held in rotation too.
COARSE = {"mesh.element_size_m": 0.08, "reduction.modes_count": 12, "reduction.modes_tolerance_ratio": 0.0,
          "reduction.rear_wheels": "joined"}


@pytest.fixture(scope="module")
def coarse(p):
    return FB.build(p, FB.load_params(overrides=COARSE))


@pytest.fixture(scope="module")
def free_free(coarse):
    return checks.frequencies(coarse, 8)


@pytest.fixture(scope="module")
def fixed_interface_limit_Hz(coarse):
    return 0.5 * coarse.reduction.fixed_interface_Hz[-1]


# --- parameter file ---------------------------------------------------------------------------------
def test_parameter_file_has_a_source_and_a_unit_for_every_value():
    fp = FB.load_params()
    assert set(fp.values) == set(FB.SCHEMA)
    assert all(fp.source(k).strip() for k in fp.values)
    numeric = {k: v for k, v in FB.SCHEMA.items() if v in (P.POSITIVE, P.NONNEGATIVE, P.REAL)}
    bad = [k for k in numeric if not k.endswith(P.UNIT_SUFFIXES)]
    assert not bad


def _edited(tmp_path, old, new):
    text = FB.PARAM_FILE.read_text()
    assert old in text
    f = tmp_path / "body.toml"
    f.write_text(text.replace(old, new))
    return f


@pytest.mark.parametrize("old,new,match", [
    ("youngs_modulus_Pa = { value = 1.1e11", "youngs_modulus_Pa = { value = -1.1e11",
     r"cast_iron\.youngs_modulus_Pa: must be > 0"),
    ("poisson_ratio = { value = 0.26", "poisson_ratio = { value = 0.5", r"cast_iron\.poisson_ratio: must be < 0\.5"),
    ("modes_count = { value = 24", "modes_count = { value = 24.5", r"reduction\.modes_count: expected a whole number"),
    ("rear_wheels = { value = \"lumped\"", "rear_wheels = { value = \"welded\"", r"reduction\.rear_wheels: 'welded'"),
    ("front_pivots = { value = \"RBE2\"", "front_pivots = { value = \"RBE9\"", r"reduction\.front_pivots: 'RBE9'"),
    ("[mesh]", "[mesh]\nsize_m = { value = 1.0, source = \"x\" }", r"mesh\.size_m: unknown key"),
])
def test_bad_values_name_file_and_key(tmp_path, old, new, match):
    f = _edited(tmp_path, old, new)
    with pytest.raises(InputError, match=match) as exc:
        FB.load_params(f)
    assert str(f) in str(exc.value)


@pytest.mark.parametrize("key,value,match", [
    ("engine.wall_m", 0.5, r"engine\.\*: part 'engine block': wall"),
    ("axle_trumpet.end_y_m", 0.95, r"axle_trumpet\.end_y_m: must lie between"),
    ("front_support.rear_x_m", 2.3, r"front_support\.rear_x_m"),
])
def test_impossible_geometry_names_file_and_key(p, key, value, match):
    fp = FB.load_params(overrides={key: value})
    with pytest.raises(InputError, match=match) as exc:
        FB.parts(p, fp)
    assert str(FB.PARAM_FILE) in str(exc.value)


def test_a_part_that_does_not_touch_the_rest_is_an_error():
    st = Material("steel", 2.1e11, 0.3, 7850.0)
    with pytest.raises(InputError, match="falls apart into 2 pieces: part\\(s\\) loose"):
        voxel_mesh([Box("a", (0, 0, 0), (1, 0.1, 0.1), st), Box("loose", (0, 0.5, 0), (1, 0.6, 0.1), st)], 0.05, 0.01)


# --- FE building blocks -----------------------------------------------------------------------------
def test_weights_are_positive_and_centred_on_the_point():
    rng = np.random.default_rng(1)
    xyz = rng.uniform(-1, 1, (30, 3))
    w = centred_weights(xyz, [0.3, -0.2, 0.1], "test")
    assert w.min() > 0 and w.sum() == pytest.approx(1.0)
    assert np.allclose(w @ xyz, [0.3, -0.2, 0.1], atol=1e-12)
    with pytest.raises(InputError, match="not inside the hull"):
        centred_weights(xyz, [2.0, 0.0, 0.0], "test")


# --- mass properties ------------------------------------------------------------------------------
def test_mass_and_centre_of_mass_match_the_rigid_body(p, body):
    # solved exactly by the calibration (three linear conditions): round-off only
    assert body.mass_kg == pytest.approx(p["body.mass_kg"], rel=1e-9)
    com = body.com
    assert com[0] == pytest.approx(p["body.cg_x_m"], rel=1e-9)
    assert com[2] == pytest.approx(p["body.cg_z_m"], rel=1e-9)
    assert abs(com[1]) <= 5e-3 * p["rear_wheel.track_m"] / 2
    # the non-structural masses are documented items, none negative, and the castings are the majority
    items = body.info["nonstructural"]["items"]
    assert min(v["calibrated_kg"] for v in items.values()) >= 0
    assert body.info["nonstructural"]["structure_kg"] > 0.5 * p["body.mass_kg"]


def test_inertia_equals_the_boxes_and_point_masses(p, body):
    """The inertia tensor from the FE mass matrix against the same mass distribution summed by hand
    (tests/structure_inertia.py): boxes and point masses, no FE."""
    from structure_inertia import hand_inertia
    assert np.allclose(body.inertia_kg_m2(), hand_inertia(body, FB.STRUCTURE, p), rtol=1e-9, atol=1e-9)


def test_exudyn_object_mass_equals_the_fe_model(body):
    cms = body.cms()
    assert cms.totalMass == pytest.approx(body.mass_kg, rel=1e-12)
    assert np.allclose(cms.chiU, 0.0, atol=1e-9)              # the frame origin is the centre of mass
    assert np.allclose(cms.inertiaLocal[[0, 1, 2], [0, 1, 2]].sum() / 2,
                       np.trace(body.inertia_kg_m2()) / 2, rtol=1e-9)


# --- attachments ----------------------------------------------------------------------------------
def test_attachments_are_the_template_points(p, body):
    pts = FB.attachment_points(p)
    assert set(pts) == set(body.attachments) and len(pts) == 12
    assert np.allclose(pts["front bushing left"], [p["cabin.front_mount_x_m"], p["cabin.mount_y_m"], p["cabin.mount_z_m"]])
    assert np.allclose(pts["upper wishbone right pivot"], [p["body.wheelbase_m"], -p["front_axle.inner_pivot_y_m"],
                                                           p["front_axle.upper_joint_z_m"]])
    for name, a in body.attachments.items():
        assert np.allclose(a.weights @ body.nodes[a.nodes], pts[name], atol=1e-9), name
    assert body.attachment_at(pts["Panhard rod body"] + [0, 0, 5e-4]) == "Panhard rod body"
    with pytest.raises(InputError, match="no attachment within 0.001 m .* nearest is 'front bushing left'"):
        body.attachment_at(pts["front bushing left"] + [0, 0, 0.01])


# --- eigenfrequencies -------------------------------------------------------------------------------
def test_free_free_frequencies_match_the_full_model(free_free, fixed_interface_limit_Hz):
    full, red = free_free["full"], free_free["reduced"]
    assert full[0] > 20.0                                      # a free-free body: no zero left after 6 rigid modes
    assert np.all(red >= full * (1 - 1e-9))                    # Rayleigh-Ritz: from above
    kept = full < fixed_interface_limit_Hz
    assert kept.sum() >= 2
    assert np.all(np.abs(red[kept] / full[kept] - 1) < 0.01)


def test_fixed_interface_frequencies_are_exact(coarse):
    f = checks.frequencies(coarse, 8, clamp=[i.name for i in coarse.interfaces])
    assert np.allclose(f["reduced"], f["full"], rtol=1e-6)
    assert np.allclose(f["full"], coarse.reduction.fixed_interface_Hz[:8], rtol=1e-6)


def test_frequencies_with_the_rear_axle_clamped(coarse, fixed_interface_limit_Hz):
    f = checks.frequencies(coarse, 8, clamp=REAR)
    full, red = f["full"], f["reduced"]
    kept = full < fixed_interface_limit_Hz
    assert kept.sum() >= 5
    assert np.all(red >= full * (1 - 1e-9))
    assert np.all(np.abs(red[kept] / full[kept] - 1) < 0.01)


# --- statics ------------------------------------------------------------------------------------------
def test_static_deflection_under_interface_loads_is_exact(coarse):
    loads = {"front axle pendulum": [0.0, 0.0, -20e3], "front bushing left": [0.0, 0.0, -5e3],
             "Panhard rod body": [0.0, 3e3, 0.0]}
    outs = ["front axle pendulum", "front bushing left", "rear spring-damper body right", (1.7, 0.0, 1.45)]
    s = checks.static_deflection(coarse, REAR, outs, loads=loads)
    dz = s["full"]["front axle pendulum"][2]
    assert -0.02 < dz < -1e-4                                  # a few mm: the body is a cantilever from the rear axle
    for k in s["full"]:
        assert np.allclose(s["reduced"][k], s["full"][k], rtol=1e-6, atol=1e-6 * abs(dz))


@pytest.fixture(scope="module")
def unorthogonalised(coarse):
    """The same interfaces, 16 fixed-interface modes, basis left as [static, modes] (nested in the mode count)."""
    return craig_bampton(coarse.K, coarse.M, coarse.nodes, coarse.interfaces, 16, coarse.reference, orthogonalise=False)


def _with_basis(body, basis):
    b = copy.copy(body)
    b.reduction = copy.copy(body.reduction)
    b.reduction.basis = basis
    return b


def test_self_weight_deflection_inside_the_structure(coarse, unorthogonalised):
    """Self-weight loads the interior, which only the fixed-interface modes can carry: the work of gravity
    (twice the strain energy) of the nested reduced bases rises towards the full model's and never passes
    it (Ritz), and with 16 modes is within 2 %; the deflections at interior points approach the full
    model's (5 % at 16 modes: a point value converges more slowly than the energy)."""
    clamp = REAR + ["front axle support"]
    outs = [(1.7, 0.0, 1.45), (1.7, 0.0, 0.55), (0.75, 0.0, 0.55)]          # engine top and sump, transmission
    ns = unorthogonalised.n_static
    full = checks.static_deflection(coarse, clamp, outs, gravity=[0.0, 0.0, -9.81], reduced=False)
    prev = 0.0
    for n in (0, 8, 16):
        s = checks.static_deflection(_with_basis(coarse, unorthogonalised.basis[:, :ns + n]), clamp, outs,
                                     gravity=[0.0, 0.0, -9.81], full=False)
        w = s["work_J"]["reduced"]
        assert prev <= w <= full["work_J"]["full"] * (1 + 1e-9), (n, w, full["work_J"]["full"])
        prev = w
    assert w == pytest.approx(full["work_J"]["full"], rel=0.02)
    for k in full["full"]:
        f, r = full["full"][k][2], s["reduced"][k][2]
        assert f < 0 and abs(r / f - 1) < 0.05, (k, f, r)
    # and not trivially: the static modes alone miss the energy by far more than that
    s0 = checks.static_deflection(_with_basis(coarse, unorthogonalised.basis[:, :ns]), clamp, outs[:1],
                                  gravity=[0.0, 0.0, -9.81], full=False)
    assert s0["work_J"]["reduced"] < 0.9 * full["work_J"]["full"]


def test_frequencies_converge_from_above_with_the_mode_count(coarse, unorthogonalised, free_free):
    ns = unorthogonalised.n_static
    R = rigid_body_modes(coarse.nodes, coarse.com)
    import scipy.linalg as sla
    prev = None
    for n in (0, 4, 8, 12, 16):
        B = np.hstack([R, unorthogonalised.basis[:, :ns + n]])
        Kr, Mr = B.T @ (coarse.K @ B), B.T @ (coarse.M @ B)
        f = np.sqrt(np.abs(sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), eigvals_only=True)[6:12])) / 2 / np.pi
        if prev is not None:
            assert np.all(f <= prev * (1 + 1e-9)), (n, f, prev)
        prev = f
    assert np.all(prev >= free_free["full"][:6] * (1 - 1e-9))


# --- Exudyn ------------------------------------------------------------------------------------------
def _system(body, gravity):
    import exudyn as exu
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    flex = FlexibleBody(mbs, body, gravity=gravity)
    return SC, mbs, flex


def test_free_floating_body_falls_with_g_and_does_not_deform(body):
    import exudyn as exu
    from mbs import solver
    SC, mbs, flex = _system(body, (0.0, 0.0, -9.81))
    s_com = flex.sensor("front axle pendulum", "Acceleration")
    s_z = flex.sensor("rear wheel left", "Displacement")
    mbs.Assemble()
    s = solver.settings(time_step_s=1e-3, end_time_s=0.2, relative_tolerance=1e-8)
    s.timeIntegration.newton.absoluteTolerance = 1e-8
    solver.solve_dynamic(mbs, s)
    acc = np.asarray(mbs.GetSensorStoredData(s_com))[1:, 1:]
    z = np.asarray(mbs.GetSensorStoredData(s_z))
    assert np.allclose(acc, [0.0, 0.0, -9.81], atol=1e-6 * 9.81)
    assert np.allclose(z[:, 3], -0.5 * 9.81 * z[:, 0] ** 2, atol=1e-6 * 0.5 * 9.81 * 0.2 ** 2)
    assert np.abs(flex.modal_coordinates()).max() < 1e-9
    node = mbs.GetNodeOutput(flex.node_rigid, exu.OutputVariableType.Position)
    assert node[2] == pytest.approx(body.com[2] - 0.5 * 9.81 * 0.2 ** 2, abs=1e-9)


def test_exudyn_free_free_frequencies_equal_the_reduced_model(body):
    import exudyn as exu
    from mbs import solver
    SC, mbs, flex = _system(body, (0.0, 0.0, 0.0))
    mbs.Assemble()
    M, D, K, N = solver.linearise(mbs, exu.SimulationSettings())
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    f = np.sqrt(np.abs(lam)) / 2 / np.pi
    assert np.all(f[:6] < 1e-3)                                # 6 rigid-body modes
    red = checks.frequencies(body, 6, full=False)["reduced"]
    assert np.allclose(f[6:12], red, rtol=1e-6)
    dof = solver.degree_of_freedom(mbs)
    assert dof["dof"] == 6 + body.n_coordinates and dof["redundant_constraints"] == 0


def test_markers_and_sensors_follow_the_interface(coarse):
    """A load through a position marker: the virtual-node marker and sensor report the weighted mean of the
    patch nodes, and the static deflection equals the full FE model's."""
    import exudyn as exu
    from exudyn.itemInterface import LoadForceVector, MarkerBodyRigid, ObjectGround, ObjectJointGeneric
    from mbs import solver
    SC, mbs, flex = _system(coarse, (0.0, 0.0, 0.0))
    ground = mbs.AddObject(ObjectGround())
    for name in REAR:                                          # rear axle clamped: both wheel interfaces locked
        g = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=list(coarse.attachment(name).point)))
        mbs.AddObject(ObjectJointGeneric(markerNumbers=[g, flex.rigid_marker(name)], constrainedAxes=[1] * 6))
    F = [0.0, 0.0, -20e3]
    mbs.AddLoad(LoadForceVector(markerNumber=flex.marker("front axle pendulum"), loadVector=F))
    s_z = flex.sensor("front bushing left", "Displacement")
    mbs.Assemble()
    s = solver.settings()
    solver.solve_static(mbs, s)
    z_exudyn = mbs.GetSensorValues(s_z)
    # the same from the nodes of the patch
    q = flex.modal_coordinates()
    a = coarse.attachment("front bushing left")
    frame = mbs.GetNodeOutput(flex.node_rigid, exu.OutputVariableType.Displacement)
    u_patch = np.array([a.weights @ (coarse.reduction.basis[3 * a.nodes + i] @ q) for i in range(3)])
    rot = mbs.GetNodeOutput(flex.node_rigid, exu.OutputVariableType.RotationMatrix).reshape(3, 3)
    expected = frame + (rot - np.eye(3)) @ (a.point - coarse.origin) + rot @ u_patch
    assert np.allclose(z_exudyn, expected, atol=1e-9)
    full = checks.static_deflection(coarse, REAR, ["front bushing left"], loads={"front axle pendulum": F})["full"]
    assert np.allclose(z_exudyn, full["front bushing left"], rtol=2e-3, atol=2e-3 * abs(full["front bushing left"][2]))
    with pytest.raises(InputError, match="translations only"):
        flex.rigid_marker("front bushing left")


def test_ffrf_terms_equal_exudyn_interface():
    from exudyn.FEM import ObjectFFRFreducedOrderInterface
    from mbs.flexible.ffrf import ffrf_terms
    from mbs.flexible.reduction import fem_interface
    st = Material("steel", 2.1e11, 0.3, 7850.0)
    sm = voxel_mesh([Box("beam", (0, -0.05, -0.05), (1.0, 0.05, 0.05), st)], 0.05, 0.01)
    K, M = assemble(sm)
    ifs = []
    for name, x in (("left", 0.0), ("right", 1.0)):
        nodes = sm.nodes_within([x, 0, 0], 0.08)
        ifs.append(Interface(name, "RBE3", 6, nodes, centred_weights(sm.nodes[nodes], [x, 0, 0], name), [x, 0, 0]))
    red = craig_bampton(K, M, sm.nodes, ifs, 4, "left")
    local = sm.nodes - [0.5, 0.0, 0.0]
    mine = ffrf_terms(local, K, M, red.basis)
    ref = ObjectFFRFreducedOrderInterface(fem_interface(local, K, M, red.basis))
    for k in ("massMatrixReduced", "stiffnessMatrixReduced", "inertiaLocal", "chiU", "mPsiTildePsi",
              "mPsiTildePsiTilde", "mPhitTPsi", "mPhitTPsiTilde", "mXRefTildePsi", "mXRefTildePsiTilde"):
        a, b = np.asarray(getattr(mine, k)), np.asarray(getattr(ref, k))
        assert np.allclose(a, b, rtol=1e-10, atol=1e-10 * np.abs(b).max()), k
    assert mine.totalMass == pytest.approx(ref.totalMass, rel=1e-12)


def test_build_is_cached(p, body):
    assert FB.build(p) is body
    assert FB.build(p, n_modes=int(FB.load_params()["reduction.modes_count"])) is body
    t = body.info["timings_s"]
    assert set(t) >= {"assembly", "reduction", "total"}


def test_the_reduction_does_not_depend_on_what_ran_before():
    """The same structure reduced twice in one process gives the same basis to the last bit: the
    fixed-interface modes start from a fixed vector, not from ARPACK's random one (which moves on with every
    call). A square tube: its two bending directions are a cluster of equal frequencies, where a random
    start chose a different basis of the cluster each time."""
    st = Material("steel", 2.1e11, 0.3, 7850.0)
    sm = voxel_mesh([Box("tube", (0, -0.05, -0.05), (1.0, 0.05, 0.05), st)], 0.05, 0.01)
    K, M = assemble(sm)
    ifs = []
    for name, x in (("left", 0.0), ("right", 1.0)):
        nodes = sm.nodes_within([x, 0, 0], 0.08)
        ifs.append(Interface(name, "RBE3", 6, nodes, centred_weights(sm.nodes[nodes], [x, 0, 0], name), [x, 0, 0]))
    a = craig_bampton(K, M, sm.nodes, ifs, 5, "left")
    b = craig_bampton(K, M, sm.nodes, ifs, 5, "left")
    assert np.array_equal(a.basis, b.basis)
