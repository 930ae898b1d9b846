"""The controller's view of the SGP model: the compiled kernels with theta as an argument.

``spinexo.model.SGP`` fixes theta per object; the control laws need M, C, G for an estimate
that changes every step (AIDC), so they call the kernels directly on the robot's geometry,
which this class holds once as contiguous arrays. Nothing here raises on a failed forward
kinematics: the caller gets the iteration count and flags the failure itself.
"""

from __future__ import annotations

import numpy as np

from spinexo.model import SGP, kernels


class ModelTerms:
    def __init__(self, sgp: SGP):
        p = sgp.params
        self.sgp = sgp
        self.base_joints = np.ascontiguousarray(p.base_joints, dtype=float)
        self.platform_joints = np.ascontiguousarray(p.platform_joints, dtype=float)
        self.cylinder_com = np.ascontiguousarray(p.cylinder_com, dtype=float)
        self.piston_com = np.ascontiguousarray(p.piston_com, dtype=float)
        self.gravity = np.ascontiguousarray(p.gravity, dtype=float)
        self.max_force = np.asarray(p.max_force, dtype=float).copy()
        self.home_pose = sgp.home_pose
        # The geometry arguments of kernels.dynamics / regressor, for compiled callers.
        self.kernel_arguments = (self.base_joints, self.platform_joints, self.cylinder_com,
                                 self.piston_com, self.gravity)
        self.theta = sgp.theta

    def dynamics(self, pose, twist, theta):
        """M(X), C(X, X_dot), G(X) for the parameters theta (paper eqs. (1)-(4))."""
        return kernels.dynamics(pose, twist, theta, self.base_joints, self.platform_joints,
                                self.cylinder_com, self.piston_com, self.gravity)

    def regressor(self, pose, twist, acc):
        """Y with Y @ theta = M acc + C twist + G (paper eq. (16))."""
        return kernels.regressor(pose, twist, acc, self.base_joints, self.platform_joints,
                                 self.cylinder_com, self.piston_com, self.gravity)

    def leg_lengths(self, pose):
        return kernels.leg_vectors(pose, self.base_joints, self.platform_joints)[0]

    def jacobian(self, pose):
        """J with q_dot = J @ twist (row i = [s_i, (R b_i) x s_i]); tau = J^-T F."""
        _, units, rb = kernels.leg_vectors(pose, self.base_joints, self.platform_joints)
        return kernels.jacobian_from_legs(units, rb)

    def forward_kinematics(self, lengths, guess, tol: float, max_iter: int):
        """(pose, iterations, residual); iterations > max_iter means no convergence."""
        return kernels.forward_kinematics(lengths, guess, self.base_joints, self.platform_joints,
                                          tol, max_iter)

    @staticmethod
    def rotation(pose):
        return kernels.rotation(pose[3], pose[4], pose[5])

    @staticmethod
    def euler_rate_matrix(pose):
        return kernels.euler_rate_matrix(pose[3], pose[4], pose[5])
