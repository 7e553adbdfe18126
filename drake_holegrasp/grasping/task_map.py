"""The paper's task map Gamma(p) = (w_1, w_2, d, c, r) and its Jacobian (Eq. 3).

* w_j: winding number of the projection of control curve alpha_j onto the
  plane Pi_i, about M_i.
* d: mean ``|<x - M_i, T_i>|`` over the control-curve vertices (distance to Pi_i).
* c: collision potential, zero when every hand sample point is more than
  ``influence`` (1 cm) from the object, rising smoothly towards contact:
  sum_k ((rho - delta_k) / rho)^2 over points with clearance delta_k < rho.
  (The paper's text swaps the roles of c and d in one sentence; this is the
  intended meaning.)
* r: distance from the projection of the palm centre onto Pi_i to the line
  M_i + t V_i1 (keeps the hand aimed at M_i).

Everything is plain numpy: the Drake side supplies points and their
Jacobians with respect to p (10-vector, see drake_holegrasp.hand.plant).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..topology.winding import winding_number_gradient
from .distance import MeshDistanceField
from .frames import SegmentFrame

TASK_NAMES = ("w1", "w2", "d", "c", "r")
COLLISION_INFLUENCE = 0.01  # m


@dataclass
class HandKinematics:
    """Points on the hand and their Jacobians with respect to p (n_p columns).

    Attributes:
        curves: (2, 8, 3) control points of alpha_1, alpha_2.
        curve_jac: (2, 8, 3, n_p).
        palm: (3,) palm centre; palm_jac: (3, n_p).
        samples: (m, 3) collision sample points (on link axes / surfaces).
        sample_jac: (m, 3, n_p).
        sample_radius: (m,) how far the hand's surface is from each sample.
    """

    curves: np.ndarray
    curve_jac: np.ndarray
    palm: np.ndarray
    palm_jac: np.ndarray
    samples: np.ndarray
    sample_jac: np.ndarray
    sample_radius: np.ndarray


def unique_control_points(curves: np.ndarray) -> list[tuple[int, int]]:
    """Indices (curve, vertex) of the 12 distinct control points: alpha_1's eight
    plus alpha_2's own four (the palm and F3 points are shared)."""
    return [(0, k) for k in range(curves.shape[1])] + [(1, k) for k in range(4)]


def collision_potential(clearance: np.ndarray, influence: float = COLLISION_INFLUENCE):
    """Potential sum_k ((rho - delta_k)/rho)^2 over delta_k < rho, and d/d delta_k."""
    x = np.maximum(influence - clearance, 0.0) / influence
    return float((x * x).sum()), -2.0 * x / influence


def task_map(
    frame: SegmentFrame,
    kin: HandKinematics,
    distance: MeshDistanceField | None,
    influence: float = COLLISION_INFLUENCE,
) -> tuple[np.ndarray, np.ndarray]:
    """Gamma(p) and its Jacobian.

    Args:
        frame: the target segment's frame.
        kin: hand points and their Jacobians at the current p.
        distance: the object's distance field (None: no collision term).
        influence: distance at which the collision potential starts (m).

    Returns:
        (gamma (5,), jacobian (5, n_p)).
    """
    n_p = kin.curve_jac.shape[-1]
    gamma = np.zeros(5)
    jac = np.zeros((5, n_p))
    basis = frame.plane_basis  # (2, 3)
    for j in range(2):
        pts2 = frame.project(kin.curves[j])
        w, dw_dpts, _ = winding_number_gradient(pts2, (0.0, 0.0))
        gamma[j] = w
        # d w / d p = sum_k dw/dX_k . B . dx_k/dp
        jac[j] = np.einsum("ka,ab,kbp->p", dw_dpts, basis, kin.curve_jac[j])
    idx = unique_control_points(kin.curves)
    pts = np.array([kin.curves[c, k] for c, k in idx])
    pj = np.array([kin.curve_jac[c, k] for c, k in idx])
    off = frame.plane_offset(pts)
    gamma[2] = float(np.abs(off).mean())
    jac[2] = np.einsum("k,a,kap->p", np.sign(off), frame.tangent, pj) / len(pts)
    if distance is not None and len(kin.samples):
        dist, grad = distance.evaluate(kin.samples)
        value, dphi = collision_potential(dist - kin.sample_radius, influence)
        gamma[3] = value
        jac[3] = np.einsum("k,ka,kap->p", dphi, grad, kin.sample_jac)
    w_palm = float((kin.palm - frame.midpoint) @ frame.v2)
    gamma[4] = abs(w_palm)
    jac[4] = np.sign(w_palm) * (frame.v2 @ kin.palm_jac)
    return gamma, jac


@dataclass(frozen=True)
class ControllerParams:
    """Parameters of the Jacobian-transpose controller (paper Eq. 4-5).

    The paper's update is p <- p + alpha J^T (g_t - Gamma) with the step clamped
    (Sec. V-B). Ours is that equation with one named change, the task weights W. The
    controller ablation (``holegrasp experiment controller-ablation``; its committed report
    is ``results/controller_ablation/report.md``) measures what W, the step clamp and a
    tracking band each change; the band is off by default (see :data:`CONTROLLERS`).

    Attributes:
        delta: winding increase asked for at each step (the paper's 0.8).
        gain: alpha in p <- p + alpha J^T W (g_t - Gamma).
        weights: W, per task row (w1, w2, d, c, r). The paper's plain J^T is all
            ones; distances in metres are tiny next to windings, so d and r are
            weighted up to act on the scale of centimetres.
        goal: what g_t asks of d, c and r. ``"zero"``: drive them to zero, as the
            paper's text says ("the last three coordinates of g are set to zero");
            ``"current"``: Eq. 5 as printed, g_t = Gamma(p_t) + (delta, delta, 0, 0, 0),
            which leaves d, c and r with no error to act on.
        clamp: scale each step down so that no component exceeds its clamp.
        max_translation, max_rotation, max_joint: step clamps (m, rad, rad).
        tracking_band: (m, rad): the target is held this close to the measured hand
            state, so that contact does not wind it up; None: no band (the paper).
        window: iterations over which the winding increase is judged (200).
        min_increase: the winding increase over ``window`` below which the
            controller declares convergence.
        max_iterations: hard stop.
        preshape_spread, preshape_fingers: the hand's posture at the start (rad):
            the spread, and the three motors (proximal angles; 0 is the flat hand).
    """

    delta: float = 0.8
    gain: float = 0.05
    weights: tuple[float, float, float, float, float] = (1.0, 1.0, 30.0, 2.0, 30.0)
    goal: str = "zero"
    clamp: bool = True
    max_translation: float = 0.004
    max_rotation: float = 0.02
    max_joint: float = 0.03
    tracking_band: tuple[float, float] | None = None
    window: int = 200
    min_increase: float = 0.02
    max_iterations: int = 1500
    preshape_spread: float = 0.0
    preshape_fingers: float = float(np.deg2rad(45.0))

    def __post_init__(self):
        if self.goal not in ("zero", "current"):
            raise ValueError(f"ControllerParams.goal must be 'zero' or 'current', "
                             f"got {self.goal!r}")
        if len(self.weights) != 5:
            raise ValueError(f"ControllerParams.weights needs 5 entries (w1, w2, d, c, r), "
                             f"got {len(self.weights)}")

    def initial_state(self) -> np.ndarray:
        """(10,) p at the start: the start pose (zeros) with the finger pre-shape
        (spread, then the f1, f2, f3 motors; see hand.plant.STATE_NAMES)."""
        p = np.zeros(10)
        p[6] = self.preshape_spread
        p[7:] = self.preshape_fingers
        return p

    def task_error(self, gamma: np.ndarray) -> np.ndarray:
        """(5,) g_t - Gamma for task coordinates ``gamma`` (5,)."""
        if self.goal == "current":
            return np.array([self.delta, self.delta, 0.0, 0.0, 0.0])
        return np.array([self.delta, self.delta, -gamma[2], -gamma[3], -gamma[4]])


_OURS = ControllerParams()
#: Named controller configurations (``--controller``): ours; the paper's (ours without W:
#: plain J^T, the goal of d, c, r zero, the step clamped); Eq. 5 as printed; and the
#: ablation rows: ours with a tracking band of 2 cm / 0.15 rad, ours without the clamp.
CONTROLLERS: dict[str, ControllerParams] = {
    "ours": _OURS,
    "paper": replace(_OURS, weights=(1.0,) * 5),
    "paper-eq5": replace(_OURS, weights=(1.0,) * 5, goal="current"),
    "ours-with-band": replace(_OURS, tracking_band=(0.02, 0.15)),
    "ours-no-clamp": replace(_OURS, clamp=False),
}


def controller_params(name: str) -> ControllerParams:
    """The named configuration ``name`` of :data:`CONTROLLERS`."""
    try:
        return CONTROLLERS[name]
    except KeyError:
        raise ValueError(f"unknown controller {name!r}; choose one of "
                         f"{', '.join(CONTROLLERS)}") from None


def jacobian_transpose_step(
    p: np.ndarray,
    gamma: np.ndarray,
    jac: np.ndarray,
    params: ControllerParams,
    *,
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray:
    """One controller update p + alpha J^T W (g_t - Gamma), clamped, within limits.

    With ``params.goal == "zero"``, g_t = (w_1 + delta, w_2 + delta, 0, 0, 0), so
    g_t - Gamma = (delta, delta, -d, -c, -r) (see ControllerParams.task_error).

    Args:
        p: (10,) current state; gamma: (5,); jac: (5, 10).
        lower, upper: (10,) state limits.
    """
    step = params.gain * jac.T @ (np.asarray(params.weights) * params.task_error(gamma))
    if not params.clamp:
        return np.clip(p + step, lower, upper)
    limits = np.concatenate([np.full(3, params.max_translation),
                             np.full(3, params.max_rotation),
                             np.full(len(p) - 6, params.max_joint)])
    ratio = np.max(np.abs(step) / limits)
    if ratio > 1.0:
        step = step / ratio
    return np.clip(p + step, lower, upper)
