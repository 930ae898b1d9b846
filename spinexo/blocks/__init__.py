"""The controllers' building blocks, one python-control system per concept.

Every factory has the signature ``factory(model: ModelTerms, *, dt, name, where, **params)``
and returns a discrete-time ``control.NonlinearIOSystem`` with named signals (see
``spinexo.blocks.core``); ``spinexo.controllers`` composes them with ``control.interconnect``.
"""

from spinexo.blocks.aidc import aidc
from spinexo.blocks.core import ParamReader, make_block, names
from spinexo.blocks.idc import idc
from spinexo.blocks.impedance import impedance
from spinexo.blocks.joint_pid import joint_pid
from spinexo.blocks.lqr import lqr
from spinexo.blocks.model_terms import ModelTerms
from spinexo.blocks.pose_estimator import pose_estimator
from spinexo.blocks.supervisor import supervisor
from spinexo.blocks.trajectory import trajectory
from spinexo.blocks.wrench_estimator import wrench_estimator
from spinexo.blocks.wrench_to_duty import wrench_to_duty

__all__ = ["ModelTerms", "ParamReader", "aidc", "idc", "impedance", "joint_pid", "lqr",
           "make_block", "names", "pose_estimator", "supervisor", "trajectory",
           "wrench_estimator", "wrench_to_duty"]
