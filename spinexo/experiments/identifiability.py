"""How well a recorded motion excites the AIDC regressor (paper eqs. (16), (18), (24)).

The adaptation (eq. (21)) moves theta^ along Phi^T B^T P e with Phi = M^-1 Y; the estimate
converges only in the directions that the motion excites persistently (Craig, Hsu & Sastry;
reference/facts.md section 3). The measure is the mean Gram matrix of Phi along the motion,

    W = (1/T) integral  Phi_s^T Phi_s dt,   Phi_s = M^-1 Y diag(theta),

with the columns scaled by the true parameters, so that W compares *relative* parameter errors:
for a relative error direction u (|u| = 1), sqrt(u^T W u) is the RMS acceleration mismatch
(m/s^2 and rad/s^2 mixed, as in the twist) that this error causes through the model. Small
singular values of W (restricted to the adapted parameters) are the combinations the motion
cannot identify.
"""

from dataclasses import dataclass

import numpy as np

from spinexo.model import SGP, THETA_NAMES


@dataclass(frozen=True)
class Excitation:
    names: tuple[str, ...]        # the parameters considered
    singular_values: np.ndarray   # of W restricted to them, descending
    directions: np.ndarray        # (k, k): column j is the relative-error direction of value j

    @property
    def condition(self) -> float:
        return float(self.singular_values[0] / self.singular_values[-1])

    def weakest(self) -> str:
        """The least excited direction as text, e.g. '0.71 m_cylinder - 0.70 m_piston'."""
        u = self.directions[:, -1]
        u = u * np.sign(u[np.argmax(np.abs(u))])
        text = " ".join(f"{'-' if c < 0 else '+'} {abs(c):.2f} {n}"
                        for c, n in zip(u, self.names) if abs(c) >= 0.05)
        return text.removeprefix("+ ")


def accelerations(time: np.ndarray, twists: np.ndarray) -> np.ndarray:
    """Twist rates (n, 6) of a recorded twist by central differences."""
    return np.gradient(twists, time, axis=0)


def relative_gram(sgp: SGP, time: np.ndarray, poses: np.ndarray, twists: np.ndarray,
                  accel: np.ndarray) -> np.ndarray:
    """W of the module docstring (7 x 7) along a motion sampled at ``time`` (trapezoid rule)."""
    weights = np.gradient(time)          # trapezoid weights on a (possibly uneven) grid
    gram = np.zeros((7, 7))
    for X, V, A, w in zip(poses, twists, accel, weights):
        M, _, _ = sgp.dynamics(X, V)
        phi = np.linalg.solve(M, sgp.regressor(X, V, A)) * sgp.theta
        gram += w * (phi.T @ phi)
    return gram / (weights.sum())


def excitation(gram: np.ndarray, adapted) -> Excitation:
    """Singular values and directions of ``gram`` restricted to the parameters ``adapted``
    (7 booleans, e.g. Gamma's diagonal > 0)."""
    selected = np.flatnonzero(np.asarray(adapted, dtype=bool))
    sub = gram[np.ix_(selected, selected)]
    u, s, _ = np.linalg.svd(sub)
    return Excitation(tuple(THETA_NAMES[i] for i in selected), s, u)
