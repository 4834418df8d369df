"""Bad input gets a clear error naming the parameter; edge cases get the right answer.

Covers small models in ``fl.modes`` (1 to 6 elements), the checks of
``shift`` and of overflowing states and beams, the material and section
checks, the bool flags, and the round-off of large Euler–Bernoulli statics.
"""

import numpy as np
import pytest
import scipy.linalg as sla

import flexlink as fl

MAT = fl.Material(E=70e9, rho=3000.0, G=26.3e9)
SEC = fl.Section(A=4e-4, Iy=2e-7, Iz=4e-7, shear_factor=5 / 6)


def model(n_elements, theory="euler-bernoulli", length=10.0):
    return fl.BeamModel(fl.Beam.uniform(length, MAT, SEC, n_elements=n_elements, theory=theory))


def dense_frequencies(m, state):
    """Oracle: ``scipy.linalg.eig`` of the first-order form from the dense system matrices."""
    sys = m.system(state)
    M, C, K = sys.M.toarray(), sys.C.toarray(), sys.K.toarray()
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    lam = sla.eig(A, B, right=False)
    lam = lam[np.isfinite(lam)]
    return np.sort(lam.imag[lam.imag > 0])


# ----------------------------------------------------------------- item 1
@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
@pytest.mark.parametrize("n_elements", [1, 2, 3, 4, 5, 6])
@pytest.mark.parametrize("omega", [0.0, 3.0])
@pytest.mark.parametrize("method", ["auto", "sparse", "dense"])
def test_modes_small_models_match_dense_oracle(theory, n_elements, omega, method):
    m = model(n_elements, theory)
    state = fl.SupportState(omega=[0.0, 0.3 * omega, omega])
    ref = dense_frequencies(m, state)
    found = fl.modes(m, state, method=method)  # default n = 6, capped at n_dof
    assert len(found) == min(6, m.n_dof)
    # Both are double-precision eigensolves of the same well-conditioned
    # small problem (at most 30 DOFs); the lowest frequencies agree to ~1e-12,
    # 1e-9 leaves room for the spread between the lowest and the axial modes.
    np.testing.assert_allclose(found.omega, ref[: len(found)], rtol=1e-9)
    assert found.stable
    two = fl.modes(m, state, n=2, method=method)
    np.testing.assert_allclose(two.omega, ref[:2], rtol=1e-9)


def test_modes_explicit_n_above_dof_count_is_an_error():
    with pytest.raises(ValueError, match="n must be an integer in 1..5"):
        fl.modes(model(1), n=6)


# ----------------------------------------------------------------- item 2
@pytest.mark.parametrize("shift", [float("nan"), float("inf"), -float("inf"), "a", True, 1j])
def test_bad_shift_is_named(shift):
    with pytest.raises(ValueError, match="shift"):
        fl.modes(model(20), shift=shift)


def test_large_shift_converges_or_fails_fast():
    m = model(20)
    ref = fl.modes(m)
    import time

    t0 = time.perf_counter()
    far = fl.modes(m, shift=1e4)  # small model: the dense fallback solves it
    assert time.perf_counter() - t0 < 2.0  # it ran 3 s into ArpackNoConvergence before
    # A real shift far from the imaginary-axis eigenvalues costs accuracy in
    # the Krylov phase only; the dense fallback is as accurate as shift=0.
    np.testing.assert_allclose(far.omega, ref.omega, rtol=1e-9)


def test_large_shift_on_a_large_model_raises_naming_shift():
    with pytest.raises(RuntimeError, match="shift"):
        fl.modes(model(200), shift=1e4)


def test_overflowing_state_is_named():
    m = model(20)
    state = fl.SupportState(omega=[0.0, 0.0, 1e200])
    with pytest.raises(ValueError, match="state .*omega"):
        fl.modes(m, state)
    with pytest.raises(ValueError, match="state .*omega"):
        m.static(state)


def test_overflowing_beam_is_named():
    with pytest.raises(ValueError, match="beam: .*overflow"):
        model(20, length=1e-100)


# ----------------------------------------------------------------- item 3
@pytest.mark.parametrize("nu", [-12 / 11, -1.0, 0.5, 5.0, float("nan"), "0.3"])
@pytest.mark.parametrize(
    "make",
    [
        lambda nu: fl.Section.rectangle(0.04, 0.01, nu=nu),
        lambda nu: fl.Section.circle(0.04, nu=nu),
        lambda nu: fl.Section.tube(0.04, 0.002, nu=nu),
    ],
)
def test_section_nu_is_checked(make, nu):
    with pytest.raises(ValueError, match="nu"):
        make(nu)


def test_section_cowper_factors_in_range():
    # Cowper's formulas at nu = 0.3 (values from the formulas by hand):
    # rectangle 10·1.3/(12+3.3) = 0.849673..., circle 6·1.3/(7+1.8) = 0.886363...
    assert fl.Section.rectangle(0.04, 0.01, nu=0.3).shear_factor == pytest.approx(13 / 15.3)
    assert fl.Section.circle(0.04, nu=0.3).shear_factor == pytest.approx(7.8 / 8.8)


@pytest.mark.parametrize("mu", [1.2, 0.0, -0.5])
def test_shear_factor_must_lie_in_unit_interval(mu):
    with pytest.raises(ValueError, match="shear_factor"):
        fl.Section(A=1e-4, Iy=1e-9, Iz=1e-9, shear_factor=mu)


def test_shear_factor_one_is_allowed():
    assert fl.Section(A=1e-4, Iy=1e-9, Iz=1e-9, shear_factor=1.0).shear_factor == 1.0


def test_material_G_implying_bad_poisson_ratio():
    with pytest.raises(ValueError, match=r"Material\.G .*nu = E/\(2G\) - 1 = 34"):
        fl.Material(E=70e9, rho=3000.0, G=1e9)  # 70/2 - 1 = 34
    with pytest.raises(ValueError, match=r"Material\.G"):
        fl.Material(E=70e9, rho=3000.0, G=70e9 / 3)  # nu = 0.5 exactly: excluded


@pytest.mark.parametrize("flag", ["no", 0, 1, None, "False"])
def test_motion_induced_stiffness_must_be_bool(flag):
    with pytest.raises(ValueError, match="motion_induced_stiffness"):
        fl.BeamModel(fl.Beam.uniform(1.0, MAT, SEC, n_elements=2), motion_induced_stiffness=flag)


def test_motion_induced_stiffness_accepts_numpy_bool():
    m = fl.BeamModel(
        fl.Beam.uniform(1.0, MAT, SEC, n_elements=2), motion_induced_stiffness=np.False_
    )
    assert m.motion_induced_stiffness is False


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(E=True, rho=3000.0), "Material.E"),
        (dict(E=70e9, rho=np.True_), "Material.rho"),
        (dict(E=70e9, rho=3000.0, G=False), "Material.G"),
        (dict(E="70e9", rho=3000.0), "Material.E"),
    ],
)
def test_bools_and_strings_are_not_numbers(kwargs, word):
    with pytest.raises(ValueError, match=word):
        fl.Material(**kwargs)


# ----------------------------------------------------------------- item 7
@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
@pytest.mark.parametrize("n_elements", [100, 2000])
def test_static_tip_deflection_of_a_fine_mesh(theory, n_elements):
    # Cubic Hermite (EB) and interdependent (Timoshenko) elements reproduce
    # the tip deflection of a tip-loaded uniform cantilever exactly in exact
    # arithmetic, so the oracle is the closed form PL³/3EI (+ PL/µGA).
    L, P = 10.0, 1.0
    m = model(n_elements, theory, length=L)
    ref = P * L**3 / (3 * MAT.E * SEC.Iz)
    if theory == "timoshenko":
        ref += P * L / (SEC.shear_factor * MAT.G * SEC.A)
    d = m.static(load=m.tip_load(v=P))
    # A plain LU solve was 1.4e-3 off at 2000 EB elements (n⁴ conditioning);
    # the refined solve measures ~1e-15. 1e-12 is far below the old error and
    # leaves a margin of 1000 over the measured round-off.
    assert d[m.dofs.tip("v")] == pytest.approx(ref, rel=1e-12)


def test_static_rotating_matches_dense_solve():
    # With the motion terms in K (rotation, motion-induced stiffness), the
    # refined solve must still solve K d = F: oracle numpy's dense solve on a
    # small mesh, where the plain solve is accurate to ~1e-12.
    m = model(30)
    state = fl.SupportState(omega=[0.0, 1.0, 4.0], acceleration=[-2.0, 0.0, 0.0])
    sys = m.system(state, load=m.tip_load(w=5.0))
    ref = np.linalg.solve(sys.K.toarray(), sys.F)
    d = m.static(state, load=m.tip_load(w=5.0))
    np.testing.assert_allclose(d, ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())
