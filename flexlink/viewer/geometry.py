"""The deformed beam as drawable geometry: tube meshes, segments, colours (pure numpy).

Nothing here needs meshcat or a server. Positions come from
:mod:`flexlink.analysis.deformed` (the axial position is ``x + s − h_v − h_w``,
with the foreshortening; the section is turned by the bending rotations), at
any number of stations per element, from the model's shape functions.

* :func:`tube`: a closed tube (vertices, triangular faces, normals) around the
  deformed centre line, in the root frame ``b``, optionally with one colour
  value per vertex (``"deflection"`` or ``"stress"``);
* :func:`segments`: the same beam as a chain of short straight pieces, one
  4×4 transform (and length) per piece: what a transform-only animation can
  carry (meshcat's);
* :func:`colormap` (viridis, from a sampled table) and :func:`colorbar_svg`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.deformed import DeformedSampler, rotation_matrices
from ..analysis.stress import stresses
from ..fe.model import BeamModel

COLOR_BY = ("none", "deflection", "stress")


# ---------------------------------------------------------------- sections
@dataclass(frozen=True)
class TubeSection:
    """A drawn cross-section: ``"circle"`` of ``radius`` or ``"rectangle"`` ``b × h`` (m).

    ``b`` runs along the section's ``y`` axis, ``h`` along ``z`` (as
    :meth:`flexlink.Section.rectangle`).
    """

    kind: str
    radius: float = 0.0
    b: float = 0.0
    h: float = 0.0

    @classmethod
    def circle(cls, radius: float) -> TubeSection:
        if not (np.isfinite(radius) and radius > 0):
            raise ValueError(f"radius must be a positive length, m; got {radius!r}")
        return cls("circle", radius=float(radius))

    @classmethod
    def rectangle(cls, b: float, h: float) -> TubeSection:
        if not (np.isfinite(b) and b > 0 and np.isfinite(h) and h > 0):
            raise ValueError(f"b and h must be positive lengths, m; got {b!r}, {h!r}")
        return cls("rectangle", b=float(b), h=float(h))

    @property
    def half_extents(self) -> tuple[float, float]:
        """Largest ``|y|`` and ``|z|`` of the section, m (the extreme fibres)."""
        if self.kind == "circle":
            return self.radius, self.radius
        return 0.5 * self.b, 0.5 * self.h

    def outline(self, n_around: int = 16) -> tuple[np.ndarray, np.ndarray]:
        """``(points (n, 2), outward normals (n, 2))`` of the outline in the ``(y, z)`` plane.

        A rectangle gets ``n_around // 4`` points per side with each corner
        doubled (sharp edges: one normal per side).
        """
        if self.kind == "circle":
            a = 2.0 * np.pi * np.arange(n_around) / n_around
            nrm = np.stack([np.cos(a), np.sin(a)], axis=-1)
            return self.radius * nrm, nrm
        m = max(n_around // 4, 2)
        t = np.linspace(-1.0, 1.0, m)
        hy, hz = self.half_extents
        pts, nrm = [], []
        for ny, nz in ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)):
            # walk each side counter-clockwise (seen from +x)
            along = np.stack([-nz * np.ones(m), ny * np.ones(m)], axis=-1) * t[:, None]
            p = np.stack([ny * hy + along[:, 0] * hy, nz * hz + along[:, 1] * hz], axis=-1)
            pts.append(p)
            nrm.append(np.tile([ny, nz], (m, 1)))
        return np.concatenate(pts), np.concatenate(nrm)


#: Most drawn pieces per element (finer than this draws nothing more, and costs memory).
MAX_PER_ELEMENT = 64

#: Thinnest drawn radius of the default section, as a fraction of the beam length.
MIN_RADIUS = 0.01


def default_section(model: BeamModel) -> TubeSection:
    """The circle of the beam's mean area ``A = EA/E``: radius ``√(A/π)``.

    At least ``MIN_RADIUS · L`` (1 % of the length) so that a slender beam
    stays visible in a view of its whole length; give ``section=`` for the
    true size. Without ``E`` (no area known), that minimum.
    """
    props = model.beam.properties
    floor = MIN_RADIUS * model.beam.length
    if props.E is not None:
        area = float(np.mean(np.asarray(props.EA) / np.asarray(props.E)))
        return TubeSection.circle(max(float(np.sqrt(area / np.pi)), floor))
    return TubeSection.circle(floor)


def as_section(model: BeamModel, section=None) -> TubeSection:
    """``None`` (the default section), a :class:`TubeSection`, a radius, or ``(b, h)``."""
    if section is None:
        return default_section(model)
    if isinstance(section, TubeSection):
        return section
    forms = "a radius in m (0.02), a rectangle (b, h) in m ((0.02, 0.01)), a TubeSection or None"
    if isinstance(section, (str, bytes, bool, np.bool_)):
        raise ValueError(f"section must be {forms}; got {section!r}")
    try:
        size = np.asarray(section, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"section must be {forms}; got {section!r}") from None
    if size.ndim == 0:
        return TubeSection.circle(float(size))
    if size.shape != (2,):
        raise ValueError(f"section must be {forms}; got {section!r} (shape {size.shape})")
    return TubeSection.rectangle(float(size[0]), float(size[1]))


def stations(model: BeamModel, per_element: int = 4) -> np.ndarray:
    """Span positions, m: ``per_element`` equal pieces per element, nodes included."""
    if (
        isinstance(per_element, (bool, np.bool_))
        or not isinstance(per_element, (int, np.integer))
        or not 1 <= per_element <= MAX_PER_ELEMENT
    ):
        raise ValueError(
            f"per_element (segments_per_element) must be an integer in 1..{MAX_PER_ELEMENT}, "
            f"got {per_element!r}"
        )
    nodes = model.beam.nodes
    f = np.arange(int(per_element)) / int(per_element)
    x = (nodes[:-1, None] + np.diff(nodes)[:, None] * f[None, :]).ravel()
    return np.append(x, nodes[-1])


# ---------------------------------------------------------------- colours
#: viridis (matplotlib's, CC0) sampled at 17 equal steps; linear in between
#: (within 0.021 of the full 256-entry table in each channel).
_VIRIDIS = np.array(
    [
        [0.267, 0.0049, 0.3294],
        [0.2823, 0.095, 0.4173],
        [0.2788, 0.1755, 0.4834],
        [0.259, 0.2515, 0.5247],
        [0.2297, 0.3224, 0.5457],
        [0.1994, 0.3876, 0.5546],
        [0.1727, 0.4488, 0.5579],
        [0.149, 0.5081, 0.5572],
        [0.1276, 0.5669, 0.5506],
        [0.1206, 0.6258, 0.5335],
        [0.1579, 0.6838, 0.5017],
        [0.2461, 0.7389, 0.452],
        [0.3692, 0.7889, 0.3829],
        [0.516, 0.8312, 0.2943],
        [0.6785, 0.8637, 0.1895],
        [0.8456, 0.8873, 0.0997],
        [0.9932, 0.9062, 0.1439],
    ]
)


def colormap(values, vmin: float | None = None, vmax: float | None = None) -> np.ndarray:
    """RGB in [0, 1] of ``values`` on viridis over ``[vmin, vmax]``, shape ``(..., 3)``."""
    v = np.asarray(values, dtype=float)
    lo = float(np.min(v)) if vmin is None else float(vmin)
    hi = float(np.max(v)) if vmax is None else float(vmax)
    u = np.clip((v - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.zeros_like(v)
    grid = np.linspace(0.0, 1.0, _VIRIDIS.shape[0])
    return np.stack([np.interp(u, grid, _VIRIDIS[:, c]) for c in range(3)], axis=-1)


def colorbar_svg(vmin: float, vmax: float, label: str, *, width: int = 96, height: int = 220):
    """A vertical colour bar legend (viridis, ``vmax`` on top) as a self-contained SVG string."""
    stops = "".join(
        f'<stop offset="{k / (len(_VIRIDIS) - 1):.4f}" stop-color="rgb('
        f'{int(round(255 * c[0]))},{int(round(255 * c[1]))},{int(round(255 * c[2]))})"/>'
        for k, c in enumerate(_VIRIDIS[::-1])
    )
    bar_h = height - 40
    ticks = ""
    for k in range(5):
        val = vmax - (vmax - vmin) * k / 4
        y = 20 + bar_h * k / 4
        ticks += (
            f'<line x1="22" x2="26" y1="{y:.1f}" y2="{y:.1f}" stroke="black"/>'
            f'<text x="28" y="{y + 4:.1f}" font-size="10" font-family="sans-serif">'
            f"{val:.3g}</text>"
        )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}">'
        f'<defs><linearGradient id="flexlink-cbar" x1="0" y1="0" x2="0" y2="1">{stops}'
        f"</linearGradient></defs>"
        f'<text x="2" y="12" font-size="11" font-family="sans-serif">{label}</text>'
        f'<rect x="4" y="20" width="18" height="{bar_h}" fill="url(#flexlink-cbar)" '
        f'stroke="black"/>{ticks}</svg>'
    )


# ---------------------------------------------------------------- the tube
@dataclass(frozen=True)
class Tube:
    """A tube mesh of a deformed beam, in the root frame ``b``.

    Attributes
    ----------
    vertices : ndarray (n, 3)
        m; ring ``i`` (station ``x[i]``) holds vertices ``i·k .. i·k + k − 1``
        (``k`` outline points); with caps, the two end centres come last.
    faces : ndarray (f, 3) of int
        Triangles, counter-clockwise seen from outside.
    normals : ndarray (n, 3)
        Unit outward normals per vertex.
    x : ndarray (m,)
        The stations, m.
    centre : ndarray (m, 3)
        The deformed centre line at the stations.
    rotations : ndarray (m, 3, 3)
        The section rotations at the stations.
    values : ndarray (n,) or None
        The colour field per vertex (m for deflection, Pa for stress).
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    x: np.ndarray
    centre: np.ndarray
    rotations: np.ndarray
    values: np.ndarray | None = None

    def colors(self, vmin=None, vmax=None) -> np.ndarray | None:
        """Per-vertex RGB of :attr:`values` (viridis), or None without a colour field."""
        return None if self.values is None else colormap(self.values, vmin, vmax)


class TubeBuilder:
    """Tube meshes of one model at fixed stations and outline (precomputed; fast per frame).

    Parameters
    ----------
    model : BeamModel
    section : TubeSection, radius, (b, h) or None
        The drawn section (default: :func:`default_section`).
    per_element : int
        Stations per element (the tube follows the shape functions between nodes).
    n_around : int
        Outline points (a rectangle: per side ``n_around // 4``, corners doubled).
    caps : bool
        Close both ends with a fan of triangles.
    """

    def __init__(self, model: BeamModel, section=None, *, per_element=4, n_around=16, caps=True):
        self.model = model
        self.section = as_section(model, section)
        self.x = stations(model, per_element)
        self.sampler = DeformedSampler(model, self.x)
        self._pts, self._nrm = self.section.outline(n_around)
        self.caps = bool(caps)
        self.faces = _tube_faces(self.x.size, self._pts.shape[0], self.caps)
        self._fibre = np.concatenate([np.zeros((self._pts.shape[0], 1)), self._pts], axis=1)
        self._fibre_n = np.concatenate([np.zeros((self._nrm.shape[0], 1)), self._nrm], axis=1)
        self._unit_stress = None

    @property
    def n_vertices(self) -> int:
        return self.x.size * self._pts.shape[0] + (2 if self.caps else 0)

    def __call__(self, d=None, *, scale: float = 1.0, color_by: str = "none") -> Tube:
        """The tube of deformation ``d`` (default: undeformed), scaled by ``scale``."""
        if color_by not in COLOR_BY:
            raise ValueError(f"color_by must be one of {COLOR_BY}, got {color_by!r}")
        model = self.model
        d = np.zeros(model.n_dof) if d is None else np.asarray(d, dtype=float)
        if d.shape != (model.n_dof,):
            raise ValueError(f"d must have shape ({model.n_dof},), got {d.shape}")
        p, R = self.sampler.frames(d, scale=scale)
        # ring i: p_i + R_i (0, y_j, z_j)
        ring = p[:, None, :] + np.einsum("iab,jb->ija", R, self._fibre)
        nrm = np.einsum("iab,jb->ija", R, self._fibre_n)
        verts = ring.reshape(-1, 3)
        normals = nrm.reshape(-1, 3)
        if self.caps:
            axis = R[:, :, 0]
            verts = np.concatenate([verts, p[[0, -1]]])
            normals = np.concatenate([normals, [-axis[0], axis[-1]]])
        values = None
        if color_by != "none":
            values = self._values(d, scale, color_by)
        return Tube(verts, self.faces, normals, self.x, p, R, values)

    def _values(self, d, scale, color_by):
        k = self._pts.shape[0]
        if color_by == "deflection":
            # the drawn (scaled) lateral deflection |(v, w)| of the station, m
            _, v, w, _, _ = self.sampler.fields(d, scale=scale)
            per = np.repeat(np.hypot(v, w), k)
            ends = per[[0, -1]]
        else:
            # the true (unscaled) normal stress at each drawn fibre (y, z), Pa:
            # σ = E s' − E y κ_v − E z κ_w (Eqs. 82–84; linear in the fibre position)
            s1 = stresses(self.model, d, self.x, r_v=1.0, r_w=1.0)
            y, z = self._pts[:, 0], self._pts[:, 1]
            per = (
                s1.axial[:, None] + s1.bending_v[:, None] * y + s1.bending_w[:, None] * z
            ).ravel()
            ends = s1.axial[[0, -1]]
        return np.concatenate([per, ends]) if self.caps else per


def _tube_faces(n_rings: int, k: int, caps: bool) -> np.ndarray:
    i = np.arange(n_rings - 1)[:, None]
    j = np.arange(k)[None, :]
    a = i * k + j
    b = i * k + (j + 1) % k
    c = a + k
    e = b + k
    # outward normals (outline counter-clockwise seen from +x): (a, b, c), (b, e, c)
    faces = np.concatenate(
        [np.stack([a, b, c], -1).reshape(-1, 3), np.stack([b, e, c], -1).reshape(-1, 3)]
    )
    if caps:
        n = n_rings * k
        root = np.stack([np.full(k, n), (np.arange(k) + 1) % k, np.arange(k)], -1)
        last = (n_rings - 1) * k
        tip = np.stack([np.full(k, n + 1), last + np.arange(k), last + (np.arange(k) + 1) % k], -1)
        faces = np.concatenate([faces, root, tip])
    return faces.astype(np.uint32)


def tube(
    model: BeamModel,
    d=None,
    section=None,
    *,
    scale: float = 1.0,
    per_element: int = 4,
    n_around: int = 16,
    caps: bool = True,
    color_by: str = "none",
) -> Tube:
    """The tube mesh of deformation ``d`` of ``model`` in the root frame (see :class:`Tube`).

    For many frames of one model, build a :class:`TubeBuilder` once.
    """
    builder = TubeBuilder(model, section, per_element=per_element, n_around=n_around, caps=caps)
    return builder(d, scale=scale, color_by=color_by)


# ---------------------------------------------------------------- segments
class SegmentBuilder:
    """A beam drawn as ``n`` straight pieces between stations (transforms only).

    Piece ``j`` joins the deformed centre points of stations ``j`` and
    ``j + 1``; its frame has ``x`` along that chord, turned about it as the
    section at the piece's middle, and its origin at the chord's midpoint.
    ``lengths`` are the chords: an animation scales a piece drawn with its
    undeformed length by ``lengths / rest_lengths``.
    """

    def __init__(self, model: BeamModel, section=None, *, per_element: int = 1):
        self.model = model
        self.section = as_section(model, section)
        self.x = stations(model, per_element)
        mid = 0.5 * (self.x[:-1] + self.x[1:])
        self._ends = DeformedSampler(model, self.x)
        self._mid = DeformedSampler(model, mid)
        self.rest_lengths = np.diff(self.x)

    @property
    def n(self) -> int:
        return self.rest_lengths.size

    def __call__(self, d=None, *, scale: float = 1.0):
        """``(transforms (..., n, 4, 4), lengths (..., n))`` in ``b`` for deformation(s) ``d``."""
        d = np.zeros(self.model.n_dof) if d is None else np.asarray(d, dtype=float)
        p = self._ends.centre_line(d, scale=scale)
        _, Rm = self._mid.frames(d, scale=scale)
        chord = p[..., 1:, :] - p[..., :-1, :]
        length = np.linalg.norm(chord, axis=-1)
        t = chord / length[..., None]
        # turn the mid-section frame so that its x axis lies along the chord (smallest turn)
        ex = Rm[..., :, 0]
        axis = np.cross(ex, t)
        sin = np.linalg.norm(axis, axis=-1)
        cos = np.sum(ex * t, axis=-1)
        angle = np.arctan2(sin, cos)
        unit = axis / np.where(sin > 1e-15, sin, 1.0)[..., None]
        Q = rotation_matrices(unit * angle[..., None]) @ Rm
        T = np.zeros(length.shape + (4, 4))
        T[..., :3, :3] = Q
        T[..., :3, 3] = 0.5 * (p[..., 1:, :] + p[..., :-1, :])
        T[..., 3, 3] = 1.0
        return T, length

    def values(self, d, color_by: str, *, scale: float = 1.0) -> np.ndarray | None:
        """One colour value per piece (at its middle), shape ``(..., n)``, or None."""
        if color_by == "none":
            return None
        d = np.asarray(d, dtype=float)
        f = self._mid.fields(d, scale=scale)
        if color_by == "deflection":
            return np.hypot(f[1], f[2])
        if color_by == "stress":
            hy, hz = self.section.half_extents
            mid = self._mid.x
            return stresses(self.model, d, mid, r_v=hy, r_w=hz).combined
        raise ValueError(f"color_by must be one of {COLOR_BY}, got {color_by!r}")
