"""The robot with its flexible links' tips as joints: the chain after a flexible link rides it.

A flexible link replaces a rigid link of the robot. Everything downstream of
the replaced link (joints, bodies, frames, further flexible links) hangs on the
link's deformed tip section, not on the rigid link. :class:`AugmentedModel`
builds a Pinocchio model in which each such tip is six joints inserted after
the joint that carries the beam's root, at the undeformed tip ``T(L)``:
prismatic x, y, z then revolute z, y, x (in the rigid tip frame), whose
coordinates ``e`` are slaved to the beam's tip DOFs by :class:`TipMap`. The
downstream joints and frames are re-parented to the last of them, their
placements taken relative to the undeformed tip; the bodies fixed to the
replaced link's downstream side move with them, the replaced link's own
inertia is left out (the beam carries it) and everything else is the robot's.
Pinocchio's algorithms on this model then give the downstream bodies' motion
on the deformed tip, their inertia and weight as seen at the tip, and the
generalised forces ``τ_e`` the tip must supply, which load the beam through
``G(d)ᵀ τ_e`` (``docs/theory.md`` §13, "The chain after a flexible link").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..fe.assembly import tip_operators
from ._pin import pinocchio

#: Names of the six tip joints, after the link's name: ``forearm_tip_px``, ...
TIP_JOINTS = ("px", "py", "pz", "rz", "ry", "rx")


def subtree(model, frame: int) -> set[int]:
    """Frames strictly below ``frame`` in the frame tree (``parentFrame``), by id."""
    below: set[int] = set()
    for k in range(1, model.nframes):
        f = k
        while f != 0:
            f = model.frames[f].parentFrame
            if f == frame:
                below.add(k)
                break
    return below


@dataclass(frozen=True)
class Carrier:
    """A flexible link whose deformed tip carries part of the robot.

    Attributes
    ----------
    link : str
        The flexible link's name.
    root_joint : int
        The joint (of the augmented model) whose body carries the beam's root.
    tip_joints : tuple of int
        The six tip joints' ids.
    idx_v : int
        The first of their six velocity (and configuration) indices.
    """

    link: str
    root_joint: int
    tip_joints: tuple
    idx_v: int


class AugmentedModel:
    """The robot's Pinocchio model with a six-joint deformed tip after each carrying link.

    Parameters
    ----------
    robot : FlexibleRobot
    frames : bool
        Give a link tip joints when only frames ride its tip (for placements, the
        viewer); the dynamics need them only where joints, bodies with mass or
        other flexible links ride it (``frames=False``).

    Attributes
    ----------
    model : pinocchio.Model
        The augmented model (``nv = robot nv + 6 × carriers``).
    robot_q, robot_v : ndarray of int
        Positions of the robot's configuration and velocity entries in the
        augmented ones.
    carriers : dict name -> Carrier
        The links whose tips carry something, by name.
    root_joint : dict name -> int
        The augmented joint carrying each flexible link's root.
    jMb : dict name -> pinocchio.SE3
        Each link's root frame in its carrying joint's frame.
    frames : ndarray of int
        The augmented frame id of each frame of the robot's model.
    """

    def __init__(self, robot, *, frames: bool = True) -> None:
        pin = pinocchio()
        src = robot.model
        self.robot = robot
        model = pin.Model()
        model.name = src.name
        model.gravity = src.gravity
        FT = pin.FrameType

        def fid(name, kind=None):
            return int(src.getFrameId(name) if kind is None else src.getFrameId(name, kind))

        # which frames each carrying link's tip takes along, and its tip placement
        carry, tipM = {}, {}
        for link in robot.links:
            if link.replaces is None:
                continue
            below = subtree(src, fid(link.replaces))
            if not below or not (frames or self._carries_mass(robot, src, below)):
                continue
            fr = src.frames[fid(link.frame)]
            fMb = pin.SE3(link.root_placement[:3, :3].copy(), link.root_placement[:3, 3].copy())
            tip = pin.SE3(np.eye(3), np.array([link.length, 0.0, 0.0]))
            carry[link.name] = (int(fr.parentJoint), below)
            tipM[link.name] = fr.placement * fMb * tip
        owner = {}  # frame id -> the carrying link that takes it along
        for name, (_, below) in carry.items():
            for k in below:
                owner.setdefault(k, name)
        inertias = robot.link_inertias()  # URDF link name -> pin.Inertia in its frame, or None
        jmap, tips = {0: 0}, {}
        lim = {k: [] for k in ("effort", "velocity", "lower", "upper", "armature", "friction",
                               "damping")}  # fmt: skip
        robot_q, robot_v = [], []
        for j in range(1, src.njoints):
            jf = fid(src.names[j], FT.JOINT)
            rider = owner.get(jf)
            parent, placement = jmap[src.parents[j]], src.jointPlacements[j]
            if rider is not None and carry[rider][0] == src.parents[j]:
                parent = tips[rider][-1]  # rides the deformed tip
                placement = tipM[rider].inverse() * placement
            jid = model.addJoint(parent, src.joints[j], placement, src.names[j])
            jmap[j] = jid
            js = src.joints[j]
            robot_q += list(range(model.joints[jid].idx_q, model.joints[jid].idx_q + js.nq))
            robot_v += list(range(model.joints[jid].idx_v, model.joints[jid].idx_v + js.nv))
            sl = slice(js.idx_v, js.idx_v + js.nv)
            sq = slice(js.idx_q, js.idx_q + js.nq)
            lim["effort"] += list(src.effortLimit[sl])
            lim["velocity"] += list(src.velocityLimit[sl])
            lim["lower"] += list(src.lowerPositionLimit[sq])
            lim["upper"] += list(src.upperPositionLimit[sq])
            lim["armature"] += list(src.armature[sl])
            lim["friction"] += list(src.friction[sl])
            lim["damping"] += list(src.damping[sl])
            for name, (pj, _) in carry.items():
                if pj != j:
                    continue
                ids, par, place = [], jid, tipM[name]
                for axis in TIP_JOINTS:
                    jm = getattr(pin, "JointModel" + axis.upper())()
                    par = model.addJoint(par, jm, place, f"{name}_tip_{axis}")
                    place = pin.SE3.Identity()
                    ids.append(par)
                    for key, value in (("effort", np.inf), ("velocity", np.inf),
                                       ("lower", -np.inf), ("upper", np.inf), ("armature", 0.0),
                                       ("friction", 0.0), ("damping", 0.0)):  # fmt: skip
                        lim[key].append(value)
                tips[name] = tuple(ids)
        # bodies: each URDF link's inertia where it now hangs; the replaced links' left out
        body = {j: pin.Inertia.Zero() for j in range(model.njoints)}
        replaced = {fid(lk.replaces) for lk in robot.links if lk.replaces is not None}
        self.removed = []
        if inertias is None:  # built in code: the merged bodies as they are (no split)
            for j in range(1, src.njoints):
                body[jmap[j]] = src.inertias[j]
        else:
            for k, f in enumerate(src.frames):
                if f.type != FT.BODY or inertias.get(f.name) is None:
                    continue
                if k in replaced:
                    self.removed.append(f.name)
                    continue
                rider = owner.get(k)
                I = inertias[f.name]  # noqa: E741
                if rider is not None and carry[rider][0] == f.parentJoint:
                    body[tips[rider][-1]] += (tipM[rider].inverse() * f.placement).act(I)
                else:
                    body[jmap[f.parentJoint]] += f.placement.act(I)
        for j in range(1, model.njoints):
            model.inertias[j] = body[j]
        # frames, in order (their parents come first)
        frames = np.zeros(src.nframes, dtype=int)
        for k in range(1, src.nframes):
            f = src.frames[k]
            rider = owner.get(k)
            parent, placement = jmap[f.parentJoint], f.placement
            if rider is not None and carry[rider][0] == f.parentJoint:
                parent, placement = tips[rider][-1], tipM[rider].inverse() * f.placement
            frames[k] = model.addFrame(
                pin.Frame(f.name, parent, int(frames[f.parentFrame]), placement, f.type)
            )
        model.effortLimit = np.array(lim["effort"])
        model.velocityLimit = np.array(lim["velocity"])
        model.lowerPositionLimit = np.array(lim["lower"])
        model.upperPositionLimit = np.array(lim["upper"])
        model.armature = np.array(lim["armature"])
        model.friction = np.array(lim["friction"])
        model.damping = np.array(lim["damping"])
        self.model = model
        self.frames = frames
        self.robot_q, self.robot_v = np.array(robot_q, dtype=int), np.array(robot_v, dtype=int)
        self.carriers = {
            name: Carrier(name, jmap[carry[name][0]], ids, model.joints[ids[0]].idx_v)
            for name, ids in tips.items()
        }
        self.root_joint, self.jMb = {}, {}
        for link in robot.links:
            f = model.frames[int(frames[fid(link.frame)])]
            fMb = pin.SE3(link.root_placement[:3, :3].copy(), link.root_placement[:3, 3].copy())
            self.root_joint[link.name] = int(f.parentJoint)
            self.jMb[link.name] = f.placement * fMb

    @staticmethod
    def _carries_mass(robot, src, below: set) -> bool:
        """Whether frames ``below`` hold a joint, a body with mass or a flexible link's root."""
        pin = pinocchio()
        inertias = robot.link_inertias()
        roots = {int(src.getFrameId(lk.frame)) for lk in robot.links}
        for k in below:
            f = src.frames[k]
            if f.type == pin.FrameType.JOINT or k in roots:
                return True
            if f.type == pin.FrameType.BODY:
                I = None if inertias is None else inertias.get(f.name)  # noqa: E741
                if inertias is None or (I is not None and I.mass > 0.0):
                    return True
        return False

    # ------------------------------------------------------------------ states
    def configuration(self, q, tips: dict | None = None) -> np.ndarray:
        """The augmented configuration of the robot's ``q`` and the tips' coordinates ``e``."""
        out = np.asarray(pinocchio().neutral(self.model), dtype=float)
        out[self.robot_q] = q
        for name, e in (tips or {}).items():
            c = self.carriers.get(name)
            if c is not None:
                out[c.idx_v : c.idx_v + 6] = e  # the tip joints have nq = nv = 1
        return out

    def velocity(self, v, tips: dict | None = None) -> np.ndarray:
        """The augmented velocity (or acceleration) of the robot's and the tips' rates."""
        out = np.zeros(self.model.nv)
        out[self.robot_v] = v
        for name, e in (tips or {}).items():
            c = self.carriers.get(name)
            if c is not None:
                out[c.idx_v : c.idx_v + 6] = e
        return out

    def placements(self, frame, Q, deformations: dict, scale: float = 1.0) -> np.ndarray:
        """World placements ``oMf`` of a robot frame over a history, ``(m, 4, 4)``.

        Parameters
        ----------
        frame : int
            The frame's id in the robot's model.
        Q : ndarray, shape (m, nq)
            The robot's configurations.
        deformations : dict name -> ndarray (m, n_dof)
            Each carrying link's deformation history (``d``); ``scale`` magnifies it.
        """
        pin = pinocchio()
        data = self.model.createData()
        fid = int(self.frames[frame])
        maps = {nm: TipMap(link.model) for nm in self.carriers
                for link in self.robot.links if link.name == nm}  # fmt: skip
        tips = {nm: m.coordinates(scale * np.asarray(deformations[nm])) for nm, m in maps.items()}
        Qa = np.empty((len(Q), self.model.nq))
        Qa[:] = pin.neutral(self.model)
        Qa[:, self.robot_q] = Q
        for nm, E in tips.items():
            c = self.carriers[nm]
            Qa[:, c.idx_v : c.idx_v + 6] = E  # the tip joints have nq = nv = 1
        out = np.empty((len(Q), 4, 4))
        for k, qa in enumerate(Qa):
            pin.framesForwardKinematics(self.model, data, qa)
            out[k] = data.oMf[fid].homogeneous
        return out


class TipMap:
    """The tip joints' coordinates as functions of a beam's deformation: ``e = E(d)``.

    ``e = (s − h, v, w, θ_z, θ_y, φ + ½ θ_y θ_z)`` at the tip, with ``θ_z = θ_v``
    (or ``ψ_v``), ``θ_y = −θ_w`` (or ``−ψ_w``), ``φ`` the twist (zero without a
    torsion field) and ``h = ½ dᵀ H d`` the foreshortening, ``H = ∫(N_v'N_v'ᵀ +
    N_w'N_w'ᵀ)`` over the span: the prismatic joints place the deformed tip, the
    revolute ones turn it by ``Rz(θ_z) Ry(θ_y) Rx(φ + ½θ_yθ_z)``, which to second
    order is ``exp([θ])`` then the twist about the normal, the rotation the model's
    tip body turns with (``docs/theory.md`` §6.1). An Euler–Bernoulli section turns
    with the axis's tangent ``(1 − ½(v'² + w'²), v', w')``, whose angles are taken
    to third order (``θ_z = v' + v'³/6 + v'w'²/2``, ``θ_y = −(w' + w'³/6)``): the
    chain's direction on a bent link to ``θ⁴``. Exact derivatives: ``ė = G(d) ḋ``,
    ``ë = G(d) d̈ + Ġ ḋ``.

    Parameters
    ----------
    model : BeamModel
    """

    def __init__(self, model) -> None:
        n, p = model.n_dof, model.dofs.per_node
        Nt, Rt = tip_operators(model.beam)  # (3, 2p) on the last element's DOFs
        last = slice(n - p, n)
        rows = np.zeros((6, n))
        rows[0:3, last] = Nt[:, p:]
        rows[3, last] = Rt[2, p:]  # θ_z
        rows[4, last] = Rt[1, p:]  # θ_y
        rows[5, last] = Rt[0, p:]  # φ
        self.rows = rows  # the linear part: e ≈ rows @ d
        self.H = model.foreshortening_band
        self.n = n
        # Euler–Bernoulli: the section turns with the axis's tangent, whose angles are
        # the slopes' to third order (an exact tangent for the chain riding the tip)
        self.tangent = model.dofs.has("theta_v")

    def coordinates(self, D) -> np.ndarray:
        """``e = E(d)`` over a history of deformations ``D (m, n)``: ``(m, 6)`` (what
        :meth:`evaluate` gives first, for all rows at once; compiled:
        :func:`~.compiled.tip_coordinates`)."""
        from . import compiled  # numba, the engine extra

        D = np.ascontiguousarray(D, dtype=float).reshape(-1, self.n)
        E = np.empty((D.shape[0], 6))
        compiled.tip_coordinates(self.rows, self.H, self.tangent, D, E)
        return E

    def evaluate(self, d, d_dot, d_ddot):
        """``(e, ė, ë, G)``: the tip coordinates, their rates, and ``G = ∂e/∂d`` (6, n).

        With the tangent's angles to third order for an Euler–Bernoulli section:
        ``θ_z = a + a³/6 + ab²/2``, ``θ_y = −(b + b³/6)`` with ``a = v'``, ``b = w'``
        (the tangent ``(1 − ½(a² + b²), a, b)`` turns by ``atan2(a, 1 − ½(a² + b²))`` and
        ``−asin(b/|t|)``), their rates by the chain rule (compiled:
        :func:`~.compiled.tip_evaluate`).
        """
        from . import compiled  # numba, the engine extra

        e, e_dot, e_ddot = np.empty(6), np.empty(6), np.empty(6)
        G = np.empty((6, self.n))
        compiled.tip_evaluate(self.rows, self.H, self.tangent, np.ascontiguousarray(d, float),
                              np.ascontiguousarray(d_dot, float),
                              np.ascontiguousarray(d_ddot, float), e, e_dot, e_ddot, G)  # fmt: skip
        return e, e_dot, e_ddot, G
