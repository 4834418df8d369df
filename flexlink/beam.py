"""Beam definition: material, cross-section, spanwise properties, the beam.

Everything here is a frozen value object in SI units. A :class:`Beam` is the
complete description that :class:`flexlink.BeamModel` turns into matrices:
its length, its properties along the span (a table of stations, linearly
interpolated between them, as blade data comes in practice), the mesh, the
beam theory and an optional rigid tip body (:class:`TipBody`).

Axes follow the spec: ``x`` along the undeformed neutral axis, ``y`` and
``z`` the principal axes of the section. ``EI_z`` resists bending in the
x–y plane (deflection ``v``), ``EI_y`` bending in the x–z plane (``w``);
``GA_y`` is the effective shear stiffness ``µGA`` for shear along ``y``
(paired with ``v``), ``GA_z`` for shear along ``z`` (paired with ``w``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _checks

#: The beam theories by canonical name, and whether each needs shear stiffnesses.
THEORIES = {"euler-bernoulli": False, "timoshenko": True}
_THEORY_ALIASES = {"eb": "euler-bernoulli", "euler": "euler-bernoulli", "timo": "timoshenko"}


def theory_name(value) -> str:
    """Canonical theory name of ``value``: a name (any case, ``_`` or space for ``-``,
    aliases ``"eb"``, ``"timo"``) or a theory object with a ``name`` (``fl.Timoshenko()``)."""
    raw = getattr(value, "name", value)
    key = raw.strip().lower().replace("_", "-").replace(" ", "-") if isinstance(raw, str) else None
    key = _THEORY_ALIASES.get(key, key)
    if key not in THEORIES:
        raise ValueError(
            f"theory must be one of {', '.join(map(repr, THEORIES))} or a flexlink Theory; "
            f"got {value!r}"
        )
    return key


@dataclass(frozen=True)
class Material:
    """Linear elastic isotropic material.

    Parameters
    ----------
    E : float
        Young's modulus, Pa.
    rho : float
        Mass density, kg/m³.
    G : float, optional
        Shear modulus, Pa. Needed for Timoshenko beams; if omitted and ``nu``
        is given, ``G = E / (2 (1 + nu))``.
    nu : float, optional
        Poisson's ratio, used only to derive ``G`` when ``G`` is omitted.
    """

    E: float
    rho: float
    G: float | None = None
    nu: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "E", _checks.positive("Material.E", self.E))
        object.__setattr__(self, "rho", _checks.positive("Material.rho", self.rho))
        if self.nu is not None:
            object.__setattr__(self, "nu", _checks.poisson("Material.nu", self.nu))
        if self.G is not None:
            G = _checks.positive("Material.G", self.G)
            implied = self.E / (2.0 * G) - 1.0
            if not implied < 0.5:  # implied > -1 holds for every E, G > 0
                raise ValueError(
                    f"Material.G = {G!r} with E = {self.E!r} implies Poisson's ratio "
                    f"nu = E/(2G) - 1 = {implied:.4g}, outside (-1, 0.5): an isotropic "
                    f"material needs G > E/3 = {self.E / 3.0:.6g} Pa (check the units of G)"
                )
            object.__setattr__(self, "G", G)
        elif self.nu is not None:
            object.__setattr__(self, "G", self.E / (2.0 * (1.0 + self.nu)))


def _cowper_rectangle(nu: float) -> float:
    return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)


def _cowper_tube(nu: float, m: float) -> float:
    # Cowper (1966), hollow circle with m = inner/outer diameter.
    q = (1.0 + m * m) ** 2
    return 6.0 * (1.0 + nu) * q / ((7.0 + 6.0 * nu) * q + (20.0 + 12.0 * nu) * m * m)


@dataclass(frozen=True)
class Section:
    """Cross-section geometry.

    Parameters
    ----------
    A : float
        Area, m².
    Iy, Iz : float
        Second moments of area about the section's principal axes ``y`` and
        ``z``, m⁴. ``Iz`` governs bending in the x–y plane (``v``).
    shear_factor : float
        Timoshenko shear coefficient ``µ`` (both directions), in (0, 1], default 5/6
        (``GA_eff = µGA``; a form factor such as 1.2 is its reciprocal).
    J : float, optional
        St. Venant torsion constant, m⁴ (kept for the torsion extension).
    """

    A: float
    Iy: float
    Iz: float
    shear_factor: float = 5.0 / 6.0
    J: float | None = None

    def __post_init__(self) -> None:
        for name in ("A", "Iy", "Iz", "shear_factor"):
            object.__setattr__(self, name, _checks.positive(f"Section.{name}", getattr(self, name)))
        if self.shear_factor > 1.0:
            raise ValueError(
                f"Section.shear_factor is the shear coefficient µ of GA_eff = µGA and must lie "
                f"in (0, 1], got {self.shear_factor!r}; a value above 1 is the reciprocal form "
                f"factor: give 1/{self.shear_factor!r} = {1.0 / self.shear_factor:.6g}"
            )
        if self.J is not None:
            object.__setattr__(self, "J", _checks.positive("Section.J", self.J))

    @classmethod
    def rectangle(
        cls, b: float, h: float, *, shear_factor: float | None = None, nu: float | None = None
    ) -> Section:
        """Solid rectangle, side ``b`` along ``y`` and side ``h`` along ``z`` (m).

        The shear factor is ``shear_factor`` if given, else Cowper's
        ``10(1+ν)/(12+11ν)`` if ``nu`` is given, else 5/6.
        """
        b = _checks.positive("b", b)
        h = _checks.positive("h", h)
        nu = None if nu is None else _checks.poisson("nu", nu)
        if shear_factor is None:
            shear_factor = 5.0 / 6.0 if nu is None else _cowper_rectangle(nu)
        a, c = max(b, h), min(b, h)
        J = a * c**3 * (1.0 / 3.0 - 0.21 * (c / a) * (1.0 - c**4 / (12.0 * a**4)))
        return cls(A=b * h, Iy=b * h**3 / 12.0, Iz=h * b**3 / 12.0, shear_factor=shear_factor, J=J)

    @classmethod
    def circle(
        cls, d: float, *, shear_factor: float | None = None, nu: float | None = None
    ) -> Section:
        """Solid circle of diameter ``d`` (m).

        The shear factor is ``shear_factor`` if given, else Cowper's
        ``6(1+ν)/(7+6ν)`` if ``nu`` is given, else 9/10.
        """
        d = _checks.positive("d", d)
        nu = None if nu is None else _checks.poisson("nu", nu)
        if shear_factor is None:
            shear_factor = 0.9 if nu is None else _cowper_tube(nu, 0.0)
        inertia = math.pi * d**4 / 64.0
        return cls(
            A=math.pi * d**2 / 4.0,
            Iy=inertia,
            Iz=inertia,
            shear_factor=shear_factor,
            J=2.0 * inertia,
        )

    @classmethod
    def tube(
        cls, d_outer: float, thickness: float, *, shear_factor: float | None = None, nu: float = 0.3
    ) -> Section:
        """Circular tube of outer diameter ``d_outer`` and wall ``thickness`` (m).

        The shear factor is ``shear_factor`` if given, else Cowper's value for
        a hollow circle at Poisson's ratio ``nu`` (default 0.3).
        """
        d_outer = _checks.positive("d_outer", d_outer)
        thickness = _checks.positive("thickness", thickness)
        if not thickness < 0.5 * d_outer:
            raise ValueError(
                f"thickness must be < d_outer/2 = {0.5 * d_outer!r} (use Section.circle for a "
                f"solid bar), got {thickness!r}"
            )
        nu = _checks.poisson("nu", nu)
        d_inner = d_outer - 2.0 * thickness
        if shear_factor is None:
            shear_factor = _cowper_tube(nu, d_inner / d_outer)
        inertia = math.pi * (d_outer**4 - d_inner**4) / 64.0
        return cls(
            A=math.pi * (d_outer**2 - d_inner**2) / 4.0,
            Iy=inertia,
            Iz=inertia,
            shear_factor=shear_factor,
            J=2.0 * inertia,
        )


_PROPERTY_NAMES = (
    "EA", "EI_y", "EI_z", "rhoA", "rhoI_y", "rhoI_z", "GA_y", "GA_z", "E", "GJ", "rhoJ",
)  # fmt: skip
#: Blade-section columns that may take any sign (docs/theory.md §5.1): the twist of
#: the principal axes (rad) and the offsets of the mass, shear and tension centres (m).
_SIGNED_NAMES = ("twist", "cm_y", "cm_z", "sc_y", "sc_z", "tc_y", "tc_z")


@dataclass(frozen=True)
class SpanProperties:
    """Section properties at stations along the span, linear in between.

    All arrays have one entry per station (shape ``(n_stations,)``).

    Parameters
    ----------
    station : array
        Positions along the span, m, strictly increasing from 0 (the root)
        to the beam length.
    EA, EI_y, EI_z : array
        Axial stiffness (N) and bending stiffnesses (N·m²).
    rhoA : array
        Mass per unit length, kg/m.
    rhoI_y, rhoI_z : array
        Rotary inertia per unit length, kg·m (Timoshenko rotary inertia).
    GA_y, GA_z : array or None
        Effective shear stiffnesses ``µGA``, N; required for Timoshenko.
    E : array or None
        Young's modulus for stress recovery, Pa; optional.
    GJ, rhoJ : array or None
        St. Venant torsional stiffness (N·m²) and polar mass moment of inertia per
        length about the mass centre (kg·m); both or neither. With them the model
        has a torsion field ``phi`` (docs/theory.md §5.1).
    twist : array or None
        Structural twist, rad: the angle, right-handed about ``x``, from ``b``'s
        ``(y, z)`` to the section's principal axes. ``EI_y``, ``EI_z``, ``rhoI_y``,
        ``rhoI_z``, ``GA_y``, ``GA_z`` are principal values about (along) those axes,
        so at zero twist they are about ``b``'s ``y`` and ``z``.
    cm_y, cm_z, sc_y, sc_z, tc_y, tc_z : array or None
        Offsets in ``b``'s ``y`` and ``z`` of the mass centre, the shear centre and
        the tension centre from the reference (elastic) axis, m. ``None`` is zero.
    """

    station: np.ndarray
    EA: np.ndarray
    EI_y: np.ndarray
    EI_z: np.ndarray
    rhoA: np.ndarray
    rhoI_y: np.ndarray
    rhoI_z: np.ndarray
    GA_y: np.ndarray | None = None
    GA_z: np.ndarray | None = None
    E: np.ndarray | None = None
    GJ: np.ndarray | None = None
    rhoJ: np.ndarray | None = None
    twist: np.ndarray | None = None
    cm_y: np.ndarray | None = None
    cm_z: np.ndarray | None = None
    sc_y: np.ndarray | None = None
    sc_z: np.ndarray | None = None
    tc_y: np.ndarray | None = None
    tc_z: np.ndarray | None = None
    _tail_mass: np.ndarray = field(init=False, repr=False, compare=False)
    _tail_moment: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        x = _checks.array1d("station", self.station)
        if x.size < 2:
            raise ValueError(f"station must hold at least 2 stations (root and tip), got {x.size}")
        if x[0] != 0.0:
            raise ValueError(
                f"station must start at 0 (the root), got station[0] = {x[0]!r}; "
                "subtract the root position from every station"
            )
        steps = np.diff(x)
        if np.any(steps <= 0.0):
            i = int(np.argmax(steps <= 0.0))
            kind = "duplicate" if steps[i] == 0.0 else "unsorted"
            raise ValueError(
                f"station must be strictly increasing; {kind} stations at index {i} and {i + 1} "
                f"({x[i]!r}, {x[i + 1]!r}): sort the table and merge duplicate rows"
            )
        object.__setattr__(self, "station", x)
        for name in _PROPERTY_NAMES:
            value = getattr(self, name)
            if value is None:
                continue
            allow_zero = name in ("rhoI_y", "rhoI_z")
            arr = _checks.array1d(
                name, value, size=x.size, positive_values=True, allow_zero=allow_zero
            )
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        for name in _SIGNED_NAMES:
            value = getattr(self, name)
            if value is None:
                continue
            arr = _checks.array1d(name, value, size=x.size)
            if not np.any(arr):
                arr = None  # an all-zero column is no column: the plain model
            else:
                arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if (self.GJ is None) != (self.rhoJ is None):
            raise ValueError(
                "torsion needs both GJ (torsional stiffness, N·m²) and rhoJ (polar mass "
                "moment of inertia per length, kg·m); got only "
                + ("GJ" if self.rhoJ is None else "rhoJ")
            )
        # Tail integrals at the stations, exact for piecewise-linear rhoA:
        # n1(x_k) = int_{x_k}^L rhoA, n2(x_k) = int_{x_k}^L rhoA eta (Simpson is exact there).
        f0, f1 = self.rhoA[:-1], self.rhoA[1:]
        seg_mass = 0.5 * steps * (f0 + f1)
        xm = 0.5 * (x[:-1] + x[1:])
        seg_moment = steps / 6.0 * (f0 * x[:-1] + 2.0 * (f0 + f1) * xm + f1 * x[1:])
        object.__setattr__(self, "_tail_mass", np.append(np.cumsum(seg_mass[::-1])[::-1], 0.0))
        object.__setattr__(self, "_tail_moment", np.append(np.cumsum(seg_moment[::-1])[::-1], 0.0))

    @property
    def length(self) -> float:
        """Span length, m."""
        return float(self.station[-1])

    def at(self, name: str, x) -> np.ndarray:
        """Property ``name`` linearly interpolated at positions ``x`` (any shape), SI units.

        A blade-section column (:data:`_SIGNED_NAMES`) that is not given is zero.
        """
        values = getattr(self, name)
        if values is None:
            if name in _SIGNED_NAMES:
                return np.zeros(np.shape(x))
            raise ValueError(f"property {name!r} is not given in this table")
        return np.interp(x, self.station, values)

    @property
    def has_torsion(self) -> bool:
        """Whether the table gives torsion properties (``GJ``, ``rhoJ``): a ``phi`` field."""
        return self.GJ is not None

    @property
    def in_plane(self) -> bool:
        """Whether the sections are symmetric about ``b``'s x–y plane.

        No twist away from 0 and ±90° (``sin 2β = 0`` to 1e-12, the tensors then have
        no y–z products) and no ``z`` offsets: only then do ``(s, v, θ_v)`` stay
        decoupled from the other fields under a motion in that plane.
        """
        twisted = self.twist is not None and np.any(np.abs(np.sin(2.0 * self.twist)) > 1e-12)
        offsets = any(getattr(self, n) is not None for n in ("cm_z", "sc_z", "tc_z"))
        return not (twisted or offsets)

    def tensor(self, name: str, x) -> np.ndarray:
        """A principal pair turned by the twist into ``b``'s ``(y, z)``, shape ``x.shape + (2, 2)``.

        ``name`` is ``"EI"``, ``"rhoI"`` or ``"GA"``: ``R(β) diag(p_y, p_z) R(β)ᵀ`` with
        ``R(β) = [[cos β, −sin β], [sin β, cos β]]`` and ``p_y, p_z`` the table's
        ``name_y``, ``name_z`` (principal values). Exact ``diag(p_y, p_z)`` at zero twist,
        and ``cos``/``sin`` below 1e-15 are taken as zero so that ±90° swaps exactly.
        """
        x = np.asarray(x, dtype=float)
        a, b = self.at(f"{name}_y", x), self.at(f"{name}_z", x)
        out = np.zeros(x.shape + (2, 2))
        if self.twist is None:
            out[..., 0, 0], out[..., 1, 1] = a, b
            return out
        beta = self.at("twist", x)
        c, s = np.cos(beta), np.sin(beta)
        c = np.where(np.abs(c) < 1e-15, 0.0, c)
        s = np.where(np.abs(s) < 1e-15, 0.0, s)
        out[..., 0, 0] = a * c * c + b * s * s
        out[..., 1, 1] = a * s * s + b * c * c
        out[..., 0, 1] = out[..., 1, 0] = (a - b) * c * s
        return out

    def tail_integral(self, x, f) -> np.ndarray:
        """``∫ₓᴸ f(η) dη`` at positions ``x`` for ``f`` a callable of positions.

        Simpson's rule on each station interval (and on the part of the interval
        that holds ``x``): exact for ``f`` cubic between stations, e.g. the product
        of two table columns (``ρA · cm_y``).
        """
        x = np.asarray(x, dtype=float)
        xs = self.station

        def simpson(a, b):
            return (b - a) / 6.0 * (f(a) + 4.0 * f(0.5 * (a + b)) + f(b))

        seg = simpson(xs[:-1], xs[1:])
        tail = np.append(np.cumsum(seg[::-1])[::-1], 0.0)
        k = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
        return simpson(x, xs[k + 1]) + tail[k + 1]

    def tail_integrals(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(∫ₓᴸ ρA dη, ∫ₓᴸ ρA η dη)`` at positions ``x`` (exact, piecewise linear).

        Units kg and kg·m; the shapes follow ``x``.
        """
        x = np.asarray(x, dtype=float)
        xs = self.station
        k = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
        x_next = xs[k + 1]
        f = np.interp(x, xs, self.rhoA)
        f_next = self.rhoA[k + 1]
        h = x_next - x
        mid = 0.5 * (x + x_next)
        part_mass = 0.5 * h * (f + f_next)
        part_moment = h / 6.0 * (f * x + 2.0 * (f + f_next) * mid + f_next * x_next)
        return part_mass + self._tail_mass[k + 1], part_moment + self._tail_moment[k + 1]


@dataclass(frozen=True)
class TipBody:
    """A rigid body fixed to the beam's tip section (a payload).

    Its points move with the tip section: with the tip translation ``u_tip``
    and the section's small rotation ``θ_tip`` the centre of mass moves by
    ``u_tip + θ_tip × offset``, and the body turns with ``θ_tip``
    (``docs/theory.md`` §6, "Tip body").

    Parameters
    ----------
    mass : float
        Mass, kg (>= 0).
    offset : array, shape (3,)
        Position of the body's centre of mass relative to the beam's tip
        point (the neutral-axis point at x = L), m, in the root frame ``b``'s
        directions (undeformed).
    inertia : array, shape (3, 3)
        Inertia tensor about the centre of mass, kg·m², in ``b``'s directions:
        symmetric, positive semi-definite, with principal moments that obey
        the triangle inequalities of a physical body (``J₁ + J₂ ≥ J₃``).
    physical : bool
        Check the triangle inequalities (default). ``False`` accepts any
        positive semi-definite tensor, as tables do whose tip inertias no body
        has (BModes' CertTest deck 2 gives 1.75, 2.5 and 10 kg·m²).
    """

    mass: float
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    physical: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "mass", _checks.positive("TipBody.mass", self.mass, allow_zero=True)
        )
        c = _checks.vector3("TipBody.offset", self.offset).copy()
        c.setflags(write=False)
        object.__setattr__(self, "offset", c)
        try:
            J = np.array(self.inertia, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(
                f"TipBody.inertia must be a (3, 3) array of numbers, got {self.inertia!r}"
            ) from None
        if J.shape != (3, 3) or not np.all(np.isfinite(J)):
            raise ValueError(f"TipBody.inertia must be a finite (3, 3) array, got shape {J.shape}")
        scale = np.abs(J).max()
        tol = 1e-12 * scale
        if np.abs(J - J.T).max() > tol:
            raise ValueError(
                f"TipBody.inertia must be symmetric (an inertia tensor), got {J.tolist()}"
            )
        J = 0.5 * (J + J.T)
        principal = np.linalg.eigvalsh(J)
        if principal[0] < -tol:
            raise ValueError(
                f"TipBody.inertia must be positive semi-definite; its principal moments are "
                f"{principal.tolist()} kg·m²"
            )
        object.__setattr__(self, "physical", _checks.flag("TipBody.physical", self.physical))
        if self.physical and principal[0] + principal[1] < principal[2] - 1e-9 * scale:
            raise ValueError(
                f"TipBody.inertia has principal moments {principal.tolist()} kg·m², which "
                "break the triangle inequality J₁ + J₂ ≥ J₃ of a physical body (check that "
                "it is taken about the centre of mass and in kg·m²)"
            )
        J.setflags(write=False)
        object.__setattr__(self, "inertia", J)

    def __eq__(self, other) -> bool:
        if not isinstance(other, TipBody):
            return NotImplemented
        return (
            self.mass == other.mass
            and np.array_equal(self.offset, other.offset)
            and np.array_equal(self.inertia, other.inertia)
        )

    __hash__ = None

    @property
    def in_plane(self) -> bool:
        """Whether the body is symmetric about ``b``'s x–y plane (``c_z = J_xz = J_yz = 0``).

        Only then do the in-plane fields ``(s, v, θ_v)`` stay decoupled from
        ``(w, θ_w)`` under a motion in that plane.
        """
        c, J = self.offset, self.inertia
        return bool(c[2] == 0.0 and J[0, 2] == 0.0 and J[1, 2] == 0.0)

    @property
    def is_point_mass(self) -> bool:
        """Zero offset and zero inertia: the body is today's point mass at the tip."""
        return not (np.any(self.offset) or np.any(self.inertia))

    def rotated(self, angle: float) -> TipBody:
        """The same body turned by ``angle`` (rad) about ``b``'s x axis (a blade's pitch).

        Returns
        -------
        TipBody
            Offset ``R c`` and inertia ``R J Rᵀ`` with ``R`` the rotation about x.
        """
        angle = _checks.finite("TipBody.rotated: angle (rad)", angle)
        c, s = math.cos(angle), math.sin(angle)
        R = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
        J = R @ self.inertia @ R.T
        return TipBody(
            self.mass, offset=R @ self.offset, inertia=0.5 * (J + J.T), physical=self.physical
        )


def _tip_body(tip_mass, tip_body) -> TipBody | None:
    """The beam's tip body from ``tip_mass=`` (a point mass) or ``tip_body=``."""
    if tip_body is not None:
        if not isinstance(tip_body, TipBody):
            raise ValueError(f"tip_body must be a flexlink.TipBody or None, got {tip_body!r}")
        if tip_mass is not None and _checks.finite("tip_mass", tip_mass) != 0.0:
            raise ValueError(
                "give either tip_mass= (a point mass) or tip_body= (a rigid body), not both; "
                f"got tip_mass={tip_mass!r} and tip_body={tip_body!r}"
            )
        return tip_body
    m = _checks.positive("tip_mass", 0.0 if tip_mass is None else tip_mass, allow_zero=True)
    return TipBody(m) if m > 0.0 else None


def _node_positions(length: float, n_elements, nodes) -> np.ndarray:
    if nodes is not None:
        xn = _checks.array1d("nodes", nodes)
        if xn.size < 2 or xn[0] != 0.0 or not math.isclose(xn[-1], length, rel_tol=1e-12):
            raise ValueError(
                f"nodes must run from 0 to the beam length {length!r} "
                f"(got {xn[:1].tolist()} ... {xn[-1:].tolist()})"
            )
        if np.any(np.diff(xn) <= 0.0):
            raise ValueError("nodes must be strictly increasing")
        xn = xn.copy()
        xn[-1] = length
        return xn
    if isinstance(n_elements, bool) or not isinstance(n_elements, (int, np.integer)):
        raise ValueError(f"n_elements must be an integer >= 1, got {n_elements!r}")
    if n_elements < 1:
        raise ValueError(f"n_elements must be >= 1, got {n_elements!r}")
    return np.linspace(0.0, length, int(n_elements) + 1)


@dataclass(frozen=True, init=False)
class Beam:
    """A straight beam clamped at its root (x = 0), free at its tip (x = L).

    Build one with :meth:`Beam.uniform` or :meth:`Beam.from_table`.

    Attributes
    ----------
    properties : SpanProperties
        Section properties along the span.
    nodes : ndarray, shape (n_elements + 1,)
        Node positions, m, from 0 to ``length``.
    theory : str
        The beam theory's canonical name, ``"euler-bernoulli"`` or ``"timoshenko"``
        (given as a name or a theory object); the FE layer supplies its shape functions.
    tip_body : TipBody or None
        The rigid body fixed to the tip section (``Beam(..., tip_mass=m)`` is
        ``TipBody(m)``); ``None`` for a free tip.
    """

    properties: SpanProperties
    nodes: np.ndarray
    theory: str
    tip_body: TipBody | None

    def __init__(
        self,
        properties: SpanProperties,
        nodes,
        theory,
        tip_mass: float = 0.0,
        *,
        tip_body: TipBody | None = None,
    ) -> None:
        if not isinstance(properties, SpanProperties):
            raise ValueError("properties must be a SpanProperties table")
        object.__setattr__(self, "properties", properties)
        theory = theory_name(theory)
        object.__setattr__(self, "theory", theory)
        object.__setattr__(self, "tip_body", _tip_body(tip_mass, tip_body))
        nodes = _node_positions(properties.length, None, nodes)
        nodes.setflags(write=False)
        object.__setattr__(self, "nodes", nodes)
        if THEORIES[theory] and (properties.GA_y is None or properties.GA_z is None):
            raise ValueError(
                "theory='timoshenko' needs shear stiffnesses GA_y and GA_z: give "
                "Material.G (or nu) for Beam.uniform, or GA_y/GA_z in the table"
            )
        if not THEORIES[theory] and (properties.sc_y is not None or properties.sc_z is not None):
            raise ValueError(
                "shear-centre offsets sc_y/sc_z need theory='timoshenko': an Euler–Bernoulli "
                "section has no shear strain for them to act on (give the table about the "
                "shear centre, i.e. the other offsets measured from it)"
            )

    @property
    def tip_mass(self) -> float:
        """Mass of the tip body, kg (0 without one); kept for compatibility."""
        return 0.0 if self.tip_body is None else self.tip_body.mass

    @property
    def has_torsion(self) -> bool:
        """Whether the beam has a torsion field ``phi`` (its table gives ``GJ``, ``rhoJ``)."""
        return self.properties.has_torsion

    @property
    def length(self) -> float:
        """Beam length, m."""
        return self.properties.length

    @property
    def n_elements(self) -> int:
        """Number of finite elements."""
        return self.nodes.size - 1

    @property
    def mass(self) -> float:
        """Total mass including the tip body, kg."""
        return float(self.properties.tail_integrals(0.0)[0]) + self.tip_mass

    @classmethod
    def uniform(
        cls,
        length: float,
        material: Material,
        section: Section,
        *,
        n_elements: int = 20,
        theory: str = "euler-bernoulli",
        tip_mass: float = 0.0,
        tip_body: TipBody | None = None,
        torsion: bool = False,
    ) -> Beam:
        """A prismatic beam of one material.

        Parameters
        ----------
        length : float
            Length, m.
        material : Material
        section : Section
        n_elements : int
            Number of equal elements (>= 1).
        theory : {"euler-bernoulli", "timoshenko"} or a Theory object
        tip_mass : float
            Point mass at the tip, kg (>= 0): ``TipBody(tip_mass)``.
        tip_body : TipBody, optional
            A rigid body fixed to the tip section (instead of ``tip_mass``).
        torsion : bool
            Add the torsion field ``phi``: ``GJ = G·J`` from ``Material.G`` and
            ``Section.J``, ``rhoJ = ρ(I_y + I_z)`` (both must be given).
        """
        length = _checks.positive("length", length)
        if not isinstance(material, Material):
            raise ValueError(f"material must be a flexlink.Material, got {material!r}")
        if not isinstance(section, Section):
            raise ValueError(f"section must be a flexlink.Section, got {section!r}")
        E, rho, G = material.E, material.rho, material.G
        shear = None if G is None else section.shear_factor * G * section.A
        torsion_columns = {}
        if _checks.flag("torsion", torsion):
            if G is None or section.J is None:
                raise ValueError(
                    "torsion=True needs Material.G (or nu) and Section.J (the St. Venant "
                    f"torsion constant); got G={G!r}, J={section.J!r}"
                )
            torsion_columns = {"GJ": G * section.J, "rhoJ": rho * (section.Iy + section.Iz)}
        props = SpanProperties(
            station=[0.0, length],
            EA=E * section.A,
            EI_y=E * section.Iy,
            EI_z=E * section.Iz,
            rhoA=rho * section.A,
            rhoI_y=rho * section.Iy,
            rhoI_z=rho * section.Iz,
            GA_y=shear,
            GA_z=shear,
            E=E,
            **torsion_columns,
        )
        return cls(
            props,
            _node_positions(length, n_elements, None),
            theory,
            tip_mass,
            tip_body=tip_body,
        )

    @classmethod
    def from_table(
        cls,
        station,
        *,
        EA,
        EI_y=None,
        EI_z=None,
        rhoA,
        rhoI_y=None,
        rhoI_z=None,
        GA_y=None,
        GA_z=None,
        E=None,
        GJ=None,
        rhoJ=None,
        twist=None,
        twist_deg=None,
        EI_flap=None,
        EI_edge=None,
        cm_y=None,
        cm_z=None,
        sc_y=None,
        sc_z=None,
        tc_y=None,
        tc_z=None,
        n_elements: int = 20,
        nodes=None,
        theory: str = "euler-bernoulli",
        tip_mass: float = 0.0,
        tip_body: TipBody | None = None,
    ) -> Beam:
        """A beam from a table of spanwise properties (linear between stations).

        Parameters
        ----------
        station : array, shape (n_stations,)
            Stations, m, strictly increasing from 0 to the length.
        EA, EI_y, EI_z, rhoA : array or float
            Properties at the stations (a scalar means constant), SI units.
            ``EI_y`` (resists ``w``, flap) and ``EI_z`` (resists ``v``, edge/lag) are
            about the section's principal axes, which the twist turns away from
            ``b``'s ``y`` and ``z``.
        EI_flap, EI_edge : array or float, optional
            Other names of ``EI_y`` and ``EI_z`` (give one of each pair).
        rhoI_y, rhoI_z : array or float, optional
            Rotary inertias per length about the principal axes through the mass
            centre, kg·m. Default ``rhoA·EI/EA`` (a homogeneous section).
        GA_y, GA_z : array or float, optional
            Shear stiffnesses ``µGA`` along the principal axes, N (required for Timoshenko).
        E : array or float, optional
            Young's modulus for stress recovery, Pa.
        GJ, rhoJ : array or float, optional
            Torsional stiffness, N·m², and polar mass moment of inertia per length
            about the mass centre, kg·m. With ``GJ`` the beam has a torsion field
            ``phi``; ``rhoJ`` defaults to ``rhoI_y + rhoI_z``.
        twist, twist_deg : array or float, optional
            Structural twist of the principal axes about ``x``, rad or degrees (one of
            the two); a constant is a pitch of the whole blade.
        cm_y, cm_z, sc_y, sc_z, tc_y, tc_z : array or float, optional
            Offsets of the mass centre, the shear centre (Timoshenko only) and the
            tension centre from the reference axis, along ``b``'s ``y`` and ``z``, m.
        n_elements : int
            Number of equal elements, unless ``nodes`` is given.
        nodes : array, optional
            Explicit node positions, m, from 0 to the length.
        theory : {"euler-bernoulli", "timoshenko"} or a Theory object
        tip_mass : float
            Point mass at the tip, kg: ``TipBody(tip_mass)``.
        tip_body : TipBody, optional
            A rigid body fixed to the tip section (instead of ``tip_mass``).
        """
        x = _checks.array1d("station", station)
        n = x.size

        def col(name, value):
            return None if value is None else _checks.array1d(name, value, size=n)

        def either(name, value, alias, other):
            if (value is None) == (other is None):
                raise ValueError(
                    f"give exactly one of {name}= and {alias}= (the same column), got "
                    + ("neither" if value is None else "both")
                )
            return value if other is None else other

        EI_y = either("EI_y", EI_y, "EI_flap", EI_flap)
        EI_z = either("EI_z", EI_z, "EI_edge", EI_edge)
        if twist is not None and twist_deg is not None:
            raise ValueError("give twist= (rad) or twist_deg= (degrees), not both")
        if twist_deg is not None:
            twist = np.radians(col("twist_deg", twist_deg))

        EA_, EI_y_, EI_z_, rhoA_ = (
            col("EA", EA),
            col("EI_y", EI_y),
            col("EI_z", EI_z),
            col("rhoA", rhoA),
        )
        if rhoI_y is None:
            rhoI_y = rhoA_ * EI_y_ / EA_
        if rhoI_z is None:
            rhoI_z = rhoA_ * EI_z_ / EA_
        rhoJ_ = rhoJ
        if rhoJ is None and GJ is not None:
            rhoJ_ = col("rhoI_y", rhoI_y) + col("rhoI_z", rhoI_z)
        props = SpanProperties(
            station=x,
            EA=EA_,
            EI_y=EI_y_,
            EI_z=EI_z_,
            rhoA=rhoA_,
            rhoI_y=col("rhoI_y", rhoI_y),
            rhoI_z=col("rhoI_z", rhoI_z),
            GA_y=col("GA_y", GA_y),
            GA_z=col("GA_z", GA_z),
            E=col("E", E),
            GJ=col("GJ", GJ),
            rhoJ=col("rhoJ", rhoJ_),
            twist=col("twist", twist),
            **{
                k: col(k, v)
                for k, v in dict(
                    cm_y=cm_y, cm_z=cm_z, sc_y=sc_y, sc_z=sc_z, tc_y=tc_y, tc_z=tc_z
                ).items()
            },
        )
        return cls(
            props,
            _node_positions(props.length, n_elements, nodes),
            theory,
            tip_mass,
            tip_body=tip_body,
        )
