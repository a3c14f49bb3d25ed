"""A literal per-point port of the thesis' lever analysis (Appendix B), kept as an oracle.

This mirrors ``LeverStaticAnalysis.m`` and ``Crosstan.m`` statement by statement (3-vectors,
``cross``, ``inv``, one Python loop iteration per lever position) with the two typos of the
printed listing fixed (``swch`` -> ``swtch``; the comments of ``Crosstan.m`` that the
listing split off their lines). It exists so tests can check the vectorised model in
`vsa_ros.model.lever` against the thesis algorithm, and so the benchmark can time the
loop it replaces. Do not use it for anything else: it is slow on purpose.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ['thesis_lever_static_analysis', 'thesis_objective']


def _crosstan(c1: np.ndarray, r1: float, r2: float, offset: np.ndarray, tb: int):
    """Crossed tangent between two circles, as ``crosstan(C1, r1, r2, L, tb)``."""
    x_axis = np.array([1.0, 0.0, 0.0])
    cros = np.cross(x_axis, offset)
    angle = math.degrees(math.atan2(cros[2], float(np.dot(x_axis, offset))))
    alpha = math.degrees(math.acos((r1 + r2) / float(np.linalg.norm(offset))))
    if tb > 0:
        alpha = -alpha
    alpha = alpha + angle
    x1 = r1 * math.cos(math.radians(alpha)) + c1[0]
    y1 = r1 * math.sin(math.radians(alpha)) + c1[1]
    beta = 180.0 + alpha
    x2 = offset[0] + r2 * math.cos(math.radians(beta)) + c1[0]
    y2 = offset[1] + r2 * math.sin(math.radians(beta)) + c1[1]
    return x1, y1, x2, y2, np.array([x2 - x1, y2 - y1, 0.0])


def _unsigned_angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    return math.degrees(math.atan2(float(np.linalg.norm(np.cross(a, b))), float(np.dot(a, b))))


def _cable_length(motor_radius, spring_radius, guide_radius, spring_center, guide_center):
    motor_center = np.zeros(3)
    xmt, ymt, xsl, ysl, t1 = _crosstan(motor_center, motor_radius, spring_radius,
                                       spring_center, 1)
    len1 = float(np.linalg.norm(t1))
    t1 = -t1
    xsr, ysr, xgt, ygt, t2 = _crosstan(spring_center, spring_radius, guide_radius,
                                       guide_center - spring_center, 0)
    len2 = float(np.linalg.norm(t2))
    right = math.degrees(math.atan2(ysr - spring_center[1], xsr - spring_center[0]))
    left = math.degrees(math.atan2(ysl - spring_center[1], xsl - spring_center[0]))
    if left < 0:
        left += 360.0
    spring_arc = 2 * math.pi * spring_radius * ((left - right) / 360.0)
    motor_ray_left = np.array([0.0, motor_radius, 0.0])
    motor_ray_right = np.array([-xmt, -ymt, 0.0])
    motor_arc = 2 * math.pi * motor_radius * (
        _unsigned_angle_deg(motor_ray_left, motor_ray_right) / 360.0)
    guide_bottom_y = guide_center[1] - guide_radius
    guide_ray_right = np.array([guide_center[0] - 1.0, guide_center[1] - guide_bottom_y, 0.0])
    guide_ray_left = np.array([guide_center[0] - xgt, guide_center[1] - ygt, 0.0])
    guide_arc = 2 * math.pi * guide_radius * (
        _unsigned_angle_deg(guide_ray_right, guide_ray_left) / 360.0)
    return spring_arc + len1 + len2 + motor_arc + guide_arc, t1, t2


def thesis_lever_static_analysis(x0, n: int = 1000):
    """Port of ``LeverStaticAnalysis(x0)``.

    Args:
        x0: the nine parameters in thesis order (R_M, R_S, R_G, R_i, L_0, θ_i [deg], K_s,
            L_i, K_c).
        n: number of lever positions (the thesis uses 1000).

    Returns:
        (theta_deg, tension, length) arrays: lever angle from the x axis, cable tension and
        cable deflection including stretch (the thesis' ``lengthArray``).
    """
    (motor_radius, spring_radius, guide_radius, r_i, spring_length, theta_i,
     spring_constant, pretension, cable_constant) = (float(v) for v in x0)
    guide_center = np.array([1.0, -(motor_radius - guide_radius), 0.0])
    spring_center = np.array([math.cos(math.radians(theta_i)) * r_i,
                              math.sin(math.radians(theta_i)) * r_i, 0.0])
    spring_point = np.array([
        spring_center[0] + (pretension + spring_length) * math.cos(math.radians(theta_i)),
        spring_center[1] + math.sin(math.radians(theta_i)) * (pretension + spring_length), 0.0])
    length0, _, _ = _cable_length(motor_radius, spring_radius, guide_radius, spring_center,
                                  guide_center)
    theta_f = math.degrees(math.asin(-(motor_radius + spring_radius) / r_i)) + 2.0
    theta = np.linspace(theta_i, theta_f, n)
    tension = np.zeros(n)
    deflection = np.zeros(n)
    for i in range(n):
        spring_center = np.array([math.cos(math.radians(theta[i])) * r_i,
                                  math.sin(math.radians(theta[i])) * r_i, 0.0])
        length, t1, t2 = _cable_length(motor_radius, spring_radius, guide_radius,
                                       spring_center, guide_center)
        deflection[i] = length0 - length
        unit1 = t1 / np.linalg.norm(t1)
        unit2 = t2 / np.linalg.norm(t2)
        spring_vec = spring_point - spring_center
        unit_spring = spring_vec / np.linalg.norm(spring_vec)
        unit_normal = -spring_center / np.linalg.norm(spring_center)
        spring_force = spring_constant * (np.linalg.norm(spring_vec) - spring_length)
        a_matrix = np.array([[unit1[0] + unit2[0], unit_normal[0]],
                             [unit1[1] + unit2[1], unit_normal[1]]])
        forces = np.linalg.inv(a_matrix) @ np.array([-spring_force * unit_spring[0],
                                                     -spring_force * unit_spring[1]])
        tension[i] = forces[0]
    return theta, tension, deflection + tension / cable_constant


def thesis_objective(tension: np.ndarray, length: np.ndarray, tol: float = 0.05) -> float:
    """Port of the objective block of ``LeverStaticAnalysis.m`` (returns +L*, not -L*).

    Keeps the thesis' choices: runs are ranked by their number of points, only the five
    longest are looked at, and runs touching either end of the sweep are not counted.
    """
    dtdl = np.diff(tension) / np.diff(length)
    dif = [abs(dtdl[i] - 2 * length[i]) - tol for i in range(len(dtdl))]
    signdif = np.sign(dif)
    swtch = [int(i) + 1 for i in np.nonzero(np.diff(np.sign(signdif)))[0]]  # 0-based
    difference = [swtch[i + 1] - swtch[i] for i in range(len(swtch) - 1)]
    order = sorted(range(len(difference)), key=lambda i: -difference[i])  # stable, 0-based
    want_odd = signdif[0] > 0          # MATLAB: 1-based run index odd <=> in band
    for rank in order[:5]:
        if (rank % 2 == 0) == want_odd:
            return float(length[swtch[rank + 1]] - length[swtch[rank]])
    return 0.0 if len(order) < 5 else 100.0
