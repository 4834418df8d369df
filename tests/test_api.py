"""Public API behaviour: bad input, modes solvers agree, stresses, property tables."""

import numpy as np
import pytest

import flexlink as fl


def _model(**kw):
    return fl.BeamModel(
        fl.Beam.uniform(
            2.0, fl.Material(E=70e9, rho=2700.0, nu=0.33), fl.Section.rectangle(0.04, 0.01), **kw
        )
    )


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(E=-1.0, rho=1.0), "Material.E"),
        (dict(E=1.0, rho=float("nan")), "Material.rho"),
        (dict(E=1.0, rho=1.0, G=0.0), "Material.G"),
        (dict(E=1.0, rho=1.0, nu=0.7), "Material.nu"),
    ],
)
def test_bad_material(kwargs, word):
    with pytest.raises(ValueError, match=word):
        fl.Material(**kwargs)


def test_bad_beam_inputs():
    mat, sec = fl.Material(E=1e9, rho=1e3), fl.Section(A=1e-4, Iy=1e-9, Iz=1e-9)
    with pytest.raises(ValueError, match="n_elements"):
        fl.Beam.uniform(1.0, mat, sec, n_elements=0)
    with pytest.raises(ValueError, match="n_elements"):
        fl.Beam.uniform(1.0, mat, sec, n_elements=2.5)
    with pytest.raises(ValueError, match="theory"):
        fl.Beam.uniform(1.0, mat, sec, theory="bernoulli-euler-x")
    with pytest.raises(ValueError, match="tip_mass"):
        fl.Beam.uniform(1.0, mat, sec, tip_mass=-1.0)
    with pytest.raises(ValueError, match="length"):
        fl.Beam.uniform(float("inf"), mat, sec)
    with pytest.raises(ValueError, match="G"):
        fl.Beam.uniform(1.0, mat, sec, theory="timoshenko")
    with pytest.raises(ValueError, match="Section.Iy"):
        fl.Section(A=1.0, Iy=-1.0, Iz=1.0)


def test_bad_property_tables():
    good = dict(
        EA=[1e6, 1e6, 1e6], EI_y=[1.0, 1.0, 1.0], EI_z=[2.0, 2.0, 2.0], rhoA=[1.0, 1.0, 1.0]
    )
    with pytest.raises(ValueError, match="unsorted"):
        fl.Beam.from_table([0.0, 2.0, 1.0], **good)
    with pytest.raises(ValueError, match="duplicate"):
        fl.Beam.from_table([0.0, 1.0, 1.0], **good)
    with pytest.raises(ValueError, match="start at 0"):
        fl.Beam.from_table([0.5, 1.0, 2.0], **good)
    with pytest.raises(ValueError, match="EI_y"):
        fl.Beam.from_table([0.0, 1.0, 2.0], **{**good, "EI_y": [1.0, 0.0, 1.0]})
    with pytest.raises(ValueError, match="rhoA.*3 entries"):
        fl.Beam.from_table([0.0, 1.0, 2.0], **{**good, "rhoA": [1.0, 1.0]})


def test_bad_state_and_vectors():
    m = _model(n_elements=4)
    with pytest.raises(ValueError, match="omega.*3-vector"):
        fl.SupportState(omega=[1.0, 2.0])
    with pytest.raises(ValueError, match="velocity.*finite"):
        fl.SupportState(velocity=[np.nan, 0, 0])
    with pytest.raises(ValueError, match="state must be"):
        m.system([0, 0, 1])
    with pytest.raises(ValueError, match="load must have shape"):
        m.system(fl.SupportState(), load=np.zeros(3))
    with pytest.raises(ValueError, match=r"n must be an integer in 1\.\.20"):
        fl.modes(m, n=0)
    with pytest.raises(ValueError, match="x must be span positions"):
        m.interpolate(np.zeros(m.n_dof), "v", [3.0])
    with pytest.raises(ValueError, match="name must be"):
        m.interpolate(np.zeros(m.n_dof), "psi_v", 1.0)  # EB has no psi


def test_sparse_and_dense_modes_agree_with_coriolis():
    m = _model(n_elements=30, theory="timoshenko")
    st = fl.SupportState(omega=[3.0, 40.0, 25.0])
    a = fl.modes(m, st, n=8, method="sparse")
    b = fl.modes(m, st, n=8, method="dense")
    # two solvers of the same eigenproblem: agreement to 1e-9 relative
    np.testing.assert_allclose(a.omega, b.omega, rtol=1e-9)
    np.testing.assert_allclose(a.frequency_hz, a.omega / (2 * np.pi))
    assert np.all(np.diff(a.omega) >= 0)
    # each returned shape solves the quadratic eigenproblem (λ²M + λC + K)X = 0
    S = m.system(fl.SupportState(omega=st.omega))
    M, C, K = S.M.toarray(), S.C.toarray(), S.K.toarray()
    for lam, x in zip(a.eigenvalues, a.shapes, strict=True):
        r = (lam * lam * M + lam * C + K) @ x
        assert np.linalg.norm(r) <= 1e-8 * np.linalg.norm(K @ x)


def test_non_uniform_table_matches_uniform_and_taper_stiffens():
    mat, sec = fl.Material(E=70e9, rho=2700.0), fl.Section.rectangle(0.04, 0.01)
    uni = fl.BeamModel(fl.Beam.uniform(2.0, mat, sec, n_elements=10))
    EA, EIy, EIz, rA = mat.E * sec.A, mat.E * sec.Iy, mat.E * sec.Iz, mat.rho * sec.A
    table = fl.BeamModel(
        fl.Beam.from_table(
            [0.0, 0.7, 2.0], EA=EA, EI_y=EIy, EI_z=EIz, rhoA=rA, E=mat.E, n_elements=10
        )
    )
    np.testing.assert_allclose(fl.modes(table, n=4).omega, fl.modes(uni, n=4).omega, rtol=1e-12)
    # a taper that thins towards the tip (mass and stiffness ∝ depth) raises the first
    # frequency: the classical tapered-cantilever result (mode 1 of a wedge > uniform)
    taper = np.array([1.0, 0.5])
    tap = fl.BeamModel(
        fl.Beam.from_table(
            [0.0, 2.0],
            EA=EA * taper,
            EI_y=EIy * taper**3,
            EI_z=EIz * taper,
            rhoA=rA * taper,
            n_elements=40,
        )
    )
    assert fl.modes(tap, n=1).omega[0] > fl.modes(uni, n=1).omega[0]


def test_stresses_of_tip_load_equal_beam_theory():
    # Tip force P: M(x) = P (L − x), σ_v = −E R* v'' = −R* M / I, σ_s = N / A; the
    # cubic element holds the exact solution, so round-off only (1e-9 relative).
    L, P, Ns = 2.0, 50.0, 800.0
    sec = fl.Section.rectangle(0.04, 0.01)
    m = _model(n_elements=5)
    d = m.static(load=m.tip_load(v=P, w=-P, s=Ns))
    x = np.linspace(0, L, 11)
    st = fl.stresses(m, d, x, r_v=0.02, r_w=0.005)
    np.testing.assert_allclose(
        st.bending_v, -0.02 * P * (L - x) / sec.Iz, rtol=1e-9, atol=1e-9 * P * L * 0.02 / sec.Iz
    )
    np.testing.assert_allclose(
        st.bending_w, 0.005 * P * (L - x) / sec.Iy, rtol=1e-9, atol=1e-9 * P * L * 0.005 / sec.Iy
    )
    np.testing.assert_allclose(st.axial, Ns / sec.A, rtol=1e-9)
    with pytest.raises(ValueError, match="r_v"):
        fl.stresses(m, d, x, r_v=float("nan"), r_w=0.0)


def test_timoshenko_stress_uses_section_rotation():
    L, P = 0.2, 1e4
    sec = fl.Section.rectangle(0.04, 0.04)
    m = fl.BeamModel(
        fl.Beam.uniform(
            L, fl.Material(E=70e9, rho=2700.0, nu=0.33), sec, n_elements=3, theory="timoshenko"
        )
    )
    d = m.static(load=m.tip_load(v=P))
    x = np.array([0.0, 0.1, 0.2])
    st = fl.stresses(m, d, x, r_v=0.02, r_w=0.02)
    np.testing.assert_allclose(st.bending_v, -0.02 * P * (L - x) / sec.Iz, rtol=1e-9, atol=1e-6)


def test_support_state_kinematics():
    # Ā_O = a_O + ω × V_O (the spec's classical acceleration), checked by hand values
    st = fl.SupportState.from_local_acceleration(
        velocity=[1.0, 2.0, 0.0], omega=[0.0, 0.0, 3.0], local_acceleration=[0.5, 0.0, 0.0]
    )
    np.testing.assert_allclose(st.acceleration, [0.5 - 6.0, 3.0, 0.0])
    # a root at radius a on a hub spinning at Ω: V_O = (0, aΩ, 0), Ā_O = (−aΩ², aΩ̇, 0)
    hub = fl.SupportState.rotation(omega=[0, 0, 2.0], alpha=[0, 0, 0.5], hub_radius=3.0)
    np.testing.assert_allclose(hub.velocity, [0.0, 6.0, 0.0])
    np.testing.assert_allclose(hub.acceleration, [-12.0, 1.5, 0.0])
    with pytest.raises(ValueError, match="hub_radius"):
        fl.SupportState.rotation(omega=[0, 0, 1.0], hub_radius=-1.0)


def test_lateral_gravity_is_a_uniform_load():
    # gravity g along -z of the body frame loads the beam like q = −ρA g: qL⁴/(8EI),
    # exact at the nodes for consistent loads (round-off only)
    m = _model(n_elements=6)
    g = 9.81
    d = m.static(fl.SupportState(gravity=[0.0, 0.0, -g]))
    sec, L = fl.Section.rectangle(0.04, 0.01), 2.0
    q = -2700.0 * sec.A * g
    assert d[m.dofs.tip("w")] == pytest.approx(q * L**4 / (8 * 70e9 * sec.Iy), rel=1e-10)
