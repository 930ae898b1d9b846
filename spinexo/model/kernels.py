"""Compiled kernels of the SGP model: rotation, inverse kinematics, Jacobian, M, C, G.

All inputs are SI (m, rad, kg). Pose X = [x, y, z, alpha, beta, gamma] with the rotation
R = Rz(gamma) @ Ry(beta) @ Rx(alpha) (fixed axes x, then y, then z; the paper's eq. (5) names
the angles, not their order, so this order is our choice). Velocities are twists
[v_p, w_p] and accelerations [v_p_dot, w_p_dot] in the base frame (paper eq. (6)).

The closed-form dynamics follow Taghirad, "Parallel Robots", ch. 5 (see
shared/reference/facts.md section 2): per leg a cylinder (mass m1, centre of mass c1 from the
base joint) and a piston (mass m2, centre of mass c_p2 from the platform joint), with the
combined transverse inertia I_xx; the platform's centre of mass is the origin of its frame.

The kernels are written as plain loops and compiled with numba (``cache=True``), so one call
costs a few microseconds instead of the tens that the same code costs as numpy calls.
"""

import numpy as np
from numba import njit

N_LEGS = 6
N_THETA = 7  # [m_p, I_pxx, I_pyy, I_pzz, m_cylinder, m_piston, I_limb_xx] (paper eq. (23))


@njit(cache=True)
def skew(r):
    """Cross-product matrix [r x], so that skew(r) @ u = r x u."""
    out = np.zeros((3, 3))
    out[0, 1], out[0, 2] = -r[2], r[1]
    out[1, 0], out[1, 2] = r[2], -r[0]
    out[2, 0], out[2, 1] = -r[1], r[0]
    return out


@njit(cache=True)
def small_matmul(A, B):
    """A @ B by plain loops: for the 3 x 3 and 3 x 6 products here this is several times faster
    than numba's '@', which calls BLAS."""
    out = np.zeros((A.shape[0], B.shape[1]))
    for r in range(A.shape[0]):
        for k in range(A.shape[1]):
            a = A[r, k]
            for c in range(B.shape[1]):
                out[r, c] += a * B[k, c]
    return out


@njit(cache=True)
def small_matvec(A, v):
    out = np.zeros(A.shape[0])
    for r in range(A.shape[0]):
        for k in range(A.shape[1]):
            out[r] += A[r, k] * v[k]
    return out


@njit(cache=True)
def rotation(alpha, beta, gamma):
    """R = Rz(gamma) Ry(beta) Rx(alpha), the platform's orientation in the base frame."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    cb, sb = np.cos(beta), np.sin(beta)
    cg, sg = np.cos(gamma), np.sin(gamma)
    out = np.empty((3, 3))
    out[0, 0] = cg * cb
    out[0, 1] = cg * sb * sa - sg * ca
    out[0, 2] = cg * sb * ca + sg * sa
    out[1, 0] = sg * cb
    out[1, 1] = sg * sb * sa + cg * ca
    out[1, 2] = sg * sb * ca - cg * sa
    out[2, 0] = -sb
    out[2, 1] = cb * sa
    out[2, 2] = cb * ca
    return out


@njit(cache=True)
def euler_rate_matrix(alpha, beta, gamma):
    """E with w_p = E @ [alpha_dot, beta_dot, gamma_dot] for R = Rz Ry Rx.

    Columns: Rz Ry e_x, Rz e_y, e_z. Singular at beta = +-90 deg, far outside the workspace.
    """
    cb, sb = np.cos(beta), np.sin(beta)
    cg, sg = np.cos(gamma), np.sin(gamma)
    out = np.zeros((3, 3))
    out[0, 0], out[1, 0], out[2, 0] = cg * cb, sg * cb, -sb
    out[0, 1], out[1, 1] = -sg, cg
    out[2, 2] = 1.0
    return out


@njit(cache=True)
def leg_vectors(pose, base_joints, platform_joints):
    """Leg vectors L_i = x + R b_i - a_i, lengths l_i, unit vectors s_i and R b_i.

    Returns (lengths (6,), units (6, 3), rotated_platform_joints (6, 3)).
    """
    R = rotation(pose[3], pose[4], pose[5])
    lengths = np.empty(N_LEGS)
    units = np.empty((N_LEGS, 3))
    rb = np.empty((N_LEGS, 3))
    for i in range(N_LEGS):
        for k in range(3):
            rb[i, k] = R[k, 0] * platform_joints[i, 0] + R[k, 1] * platform_joints[i, 1] \
                + R[k, 2] * platform_joints[i, 2]
        leg = pose[:3] + rb[i] - base_joints[i]
        lengths[i] = np.sqrt(leg[0] ** 2 + leg[1] ** 2 + leg[2] ** 2)
        units[i] = leg / lengths[i]
    return lengths, units, rb


@njit(cache=True)
def jacobian_from_legs(units, rb):
    """Row i of J is [s_i, (R b_i) x s_i], so that leg rates q_dot = J @ twist."""
    J = np.empty((N_LEGS, 6))
    for i in range(N_LEGS):
        J[i, :3] = units[i]
        J[i, 3:] = np.cross(rb[i], units[i])
    return J


@njit(cache=True)
def forward_kinematics(lengths, guess, base_joints, platform_joints, tol, max_iter):
    """Newton-Raphson on leg_lengths(X) = lengths, from the pose ``guess``.

    The Newton matrix is d l / d X = J(X) @ blkdiag(I, E(X)). Returns (pose, iterations,
    residual) where residual is the largest leg-length error in m; the caller decides whether
    it converged (iterations == max_iter + 1 means it did not).
    """
    pose = guess.copy()
    for iteration in range(max_iter + 1):
        current, units, rb = leg_vectors(pose, base_joints, platform_joints)
        error = current - lengths
        residual = np.max(np.abs(error))
        if residual < tol:
            return pose, iteration, residual
        if iteration == max_iter:
            break
        newton = jacobian_from_legs(units, rb)
        newton[:, 3:] = np.ascontiguousarray(newton[:, 3:]) @ euler_rate_matrix(pose[3], pose[4], pose[5])
        pose = pose - np.linalg.solve(newton, error)
    return pose, max_iter + 1, residual


@njit(cache=True)
def _leg_coefficients(theta, length, length_rate, c1, cp2):
    """The scalars of one leg's terms (Taghirad ch. 5, facts.md section 2), c2 = l - c_p2:
    m2, I_xx / l^2 + m_c, (2 / l) m_co l_dot, m2 c_p2 / l^2 and m_g, with
    m_c = (m1 c1^2 + m2 c2^2) / l^2, m_g = (m1 c1 + m2 c2) / l, m_co = m2 c2 / l - I_xx / l^2 - m_c.
    All are linear in theta = [..., m1, m2, I_xx]."""
    m1, m2, i_xx = theta[4], theta[5], theta[6]
    c2 = length - cp2
    m_c = (m1 * c1 * c1 + m2 * c2 * c2) / length ** 2
    m_g = (m1 * c1 + m2 * c2) / length
    m_co = m2 * c2 / length - i_xx / length ** 2 - m_c
    return m2, i_xx / length ** 2 + m_c, (2.0 / length) * m_co * length_rate, m2 * cp2 / length ** 2, m_g


@njit(cache=True)
def _accumulate_leg(M, C, G, theta, s, rb, length, length_rate, v_b, omega, c1, cp2, gravity):
    """Add one leg's J_i^T M_i J_i, J_i^T (M_i J_i_dot + C_i J_i), J_i^T G_i (paper eqs. 2-4).

    Leg terms (Taghirad ch. 5, facts.md section 2) with c2 = l - c_p2 and P = I - s s^T = -S^2:
      m_c = (m1 c1^2 + m2 c2^2) / l^2,  m_g = (m1 c1 + m2 c2) / l,
      m_co = m2 c2 / l - I_xx / l^2 - m_c,
      M_i = m2 s s^T + (I_xx / l^2 + m_c) P,
      C_i = [-(2 / l) m_co l_dot I - (m2 c_p2 / l^2) s v_B^T] S^2
          = (2 / l) m_co l_dot P + (m2 c_p2 / l^2) s (P v_B)^T,
      G_i = (m_g S^2 - m2 s s^T) g = -m_g P g - m2 (s . g) s.
    With B = [R b_i x], J_i = [I, -B], J_i_dot = [0, D], D = -[w x] B + B [w x], and B^T = -B,
    J_i^T A = [A; B A], which the accumulation below uses blockwise.
    """
    m2, transverse, coriolis, slide, m_g = _leg_coefficients(theta, length, length_rate, c1, cp2)
    p_vb = v_b - (s @ v_b) * s
    s_g = s @ gravity
    M_leg = np.empty((3, 3))
    C_leg = np.empty((3, 3))
    G_leg = np.empty(3)
    for r in range(3):
        for c in range(3):
            projector = (1.0 if r == c else 0.0) - s[r] * s[c]
            M_leg[r, c] = m2 * s[r] * s[c] + transverse * projector
            C_leg[r, c] = coriolis * projector + slide * s[r] * p_vb[c]
        G_leg[r] = -m_g * (gravity[r] - s_g * s[r]) - m2 * s_g * s[r]
    B = skew(rb)
    W = skew(omega)
    D = small_matmul(B, W) - small_matmul(W, B)
    N = np.empty((3, 6))   # M_i J_i
    K = np.empty((3, 6))   # M_i J_i_dot + C_i J_i
    N[:, :3] = M_leg
    N[:, 3:] = -small_matmul(M_leg, B)
    K[:, :3] = C_leg
    K[:, 3:] = small_matmul(M_leg, D) - small_matmul(C_leg, B)
    M[:3, :] += N
    M[3:, :] += small_matmul(B, N)
    C[:3, :] += K
    C[3:, :] += small_matmul(B, K)
    G[:3] += G_leg
    G[3:] += small_matvec(B, G_leg)


@njit(cache=True)
def _add_platform(M, C, G, theta, R, omega, gravity):
    """Platform terms: M_p = blkdiag(m_p I, R I_p R^T), C_p = blkdiag(0, [w x] R I_p R^T),
    G_p = [-m_p g; 0], with I_p = diag(I_pxx, I_pyy, I_pzz) in the platform frame."""
    inertia_base = small_matmul(small_matmul(R, np.diag(theta[1:4])), R.T.copy())
    for k in range(3):
        M[k, k] += theta[0]
        G[k] -= theta[0] * gravity[k]
    M[3:, 3:] += inertia_base
    C[3:, 3:] += small_matmul(skew(omega), inertia_base)


@njit(cache=True)
def _add_legs(M, C, G, theta, twist, lengths, units, rb, cyl_com, piston_com, gravity):
    v, omega = twist[:3], twist[3:]
    for i in range(N_LEGS):
        v_b = v + np.cross(omega, rb[i])
        _accumulate_leg(M, C, G, theta, units[i], rb[i], lengths[i], v_b @ units[i], v_b, omega,
                        cyl_com[i], piston_com[i], gravity)


@njit(cache=True)
def dynamics(pose, twist, theta, base_joints, platform_joints, cyl_com, piston_com, gravity):
    """M(X), C(X, X_dot), G(X) of M X_ddot + C X_dot + G = F (paper eqs. (1)-(4)).

    theta = [m_p, I_pxx, I_pyy, I_pzz, m_cylinder, m_piston, I_limb_xx] (paper eq. (23));
    M = M_p + sum_i M_li, and likewise C and G.
    """
    R = rotation(pose[3], pose[4], pose[5])
    lengths, units, rb = leg_vectors(pose, base_joints, platform_joints)
    M = np.zeros((6, 6))
    C = np.zeros((6, 6))
    G = np.zeros(6)
    _add_platform(M, C, G, theta, R, twist[3:], gravity)
    _add_legs(M, C, G, theta, twist, lengths, units, rb, cyl_com, piston_com, gravity)
    return M, C, G


@njit(cache=True)
def regressor(pose, twist, acc, base_joints, platform_joints, cyl_com, piston_com, gravity):
    """Y(X, X_dot, X_ddot) with Y @ theta = M X_ddot + C X_dot + G (paper eqs. (16), (24)).

    Column by column, as forces rather than matrices (the dynamics are linear in theta):
    platform (y_p of eq. (24)): m_p -> [v_dot - g; 0]; I_p,kk -> [0; r_k (r_k . w_dot) +
    w x r_k (r_k . w)] with r_k the k-th axis of the platform in the base frame. Leg i (y_i):
    the joint's velocity v_B = J_i twist and acceleration a_B = J_i acc + J_i_dot twist give the
    leg's force f = M_i a_B + C_i v_B + G_i for a unit m1, m2 or I_xx, and J_i^T f = [f; B f].
    """
    R = rotation(pose[3], pose[4], pose[5])
    lengths, units, rb = leg_vectors(pose, base_joints, platform_joints)
    v, omega, v_dot, w_dot = twist[:3], twist[3:], acc[:3], acc[3:]
    Y = np.zeros((6, N_THETA))
    Y[:3, 0] = v_dot - gravity
    for k in range(3):
        axis = np.ascontiguousarray(R[:, k])
        Y[3:, 1 + k] = axis * (axis @ w_dot) + np.cross(omega, axis) * (axis @ omega)
    unit = np.zeros(N_THETA)
    for i in range(N_LEGS):
        s = units[i]
        v_b = v + np.cross(omega, rb[i])
        # a_B = v_dot + w_dot x R b_i + w x (w x R b_i)
        a_b = v_dot + np.cross(w_dot, rb[i]) + np.cross(omega, np.cross(omega, rb[i]))
        s_a, s_v, s_g = s @ a_b, s @ v_b, s @ gravity
        p_a, p_v, p_g = a_b - s_a * s, v_b - s_v * s, gravity - s_g * s
        for k in range(4, N_THETA):
            unit[:] = 0.0
            unit[k] = 1.0
            m2, transverse, coriolis, slide, m_g = _leg_coefficients(unit, lengths[i], s_v,
                                                                     cyl_com[i], piston_com[i])
            force = (m2 * s_a * s + transverse * p_a + coriolis * p_v + slide * (p_v @ v_b) * s
                     - m_g * p_g - m2 * s_g * s)
            Y[:3, k] += force
            Y[3:, k] += np.cross(rb[i], force)
    return Y
