"""Independent references typed once for every test that checks the service against them: the
seed's Navion (Table 1 and text, as docs/model.md reads it), the reference table of an
independent implementation, and a whole-airframe aircraft with its state-space matrices written
out from docs/model.md's equations."""

import numpy as np

G_IMPERIAL = 32.174  # ft/s^2

NAVION_NUMBERS = {
    "mass": 91.55, "Ix": 1284.08, "Iz": 3234.72, "span": 33.38, "wing_chord": 5.7,
    "tail_chord": 3.1, "wing_area": 184.0, "tail_area": 12.5, "lv": 17.13, "Zv": 2.0,
    "V": 240.0, "rho": 0.00205,
    "Cy_r": 5.24, "Cy_p": 4.7, "Cl_r": 0.11, "Cl_p": -0.49, "Cl_da": 0.154,
    "Cn_r": -0.09, "Cn_p": -0.04, "Cn_da": -0.004,
    "Cl_beta_wf": -0.029, "Cn_beta_wf": -0.229, "Cy_beta_v": -2.08, "dsigma_dbeta": -0.1177,
}  # fmt: skip
"""MODEL.md's Navion, slug / ft / s and per rad."""

REFERENCE_TABLE = [
    (1, "beta", -18.458, -2.89, -18.502, -2.37),
    (4, "beta", -7.753, -6.21, -7.605, 2.81),
    (5, "beta", -3.162, -73.80, 0.147, -70.22),
    (10, "beta", -22.592, -147.48, -22.473, -150.96),
    (1, "p", 12.806, -8.61, 12.808, -8.63),
    (5, "p", 9.925, -4.69, 9.085, 10.32),
    (10, "p", 10.194, -44.10, 10.239, -44.25),
    (1, "r", 1.723, -53.48, 1.728, -53.43),
    (4, "r", 7.730, -84.17, 8.163, -77.56),
    (5, "r", 11.376, -159.93, 15.058, -159.35),
    (7, "r", -1.456, 126.13, -0.438, 116.21),
    (10, "r", -10.707, 101.82, -9.888, 93.02),
    (1, "phi", 12.806, -98.61, 12.808, -98.63),
    (5, "phi", -4.054, -94.69, -4.894, -79.68),
]
"""MODEL.md's table: omega rad/s, channel, steady dB and deg, unsteady dB and deg; dB to 3
decimals, degrees to 2, phase in (-180, 180]."""

# A light twin in a slow climb: numbers unlike the Navion's, alpha0 and theta0 well off zero.
WHOLE_AIRFRAME = {
    "mass": 160.0, "Ix": 8900.0, "Iz": 17800.0, "Ixz": 420.0, "span": 41.0,
    "wing_area": 250.0, "V": 190.0, "rho": 0.00211, "alpha0": 0.105, "theta0": 0.142,
    "Cy_beta": -0.72, "Cy_p": -0.05, "Cy_r": 0.38, "Cl_beta": -0.11, "Cl_p": -0.48,
    "Cl_r": 0.12, "Cn_beta": 0.13, "Cn_p": -0.06, "Cn_r": -0.19,
    "Cy_da": 0.0, "Cl_da": 0.17, "Cn_da": -0.012, "Cy_dr": 0.21, "Cl_dr": 0.015,
    "Cn_dr": -0.092, "sensor_x": 3.2, "sensor_z": -0.8,
    "moment_reference_x": 0.6, "moment_reference_z": 0.2,
}  # fmt: skip


def written_out_state_space(n: dict[str, float]) -> tuple[np.ndarray, ...]:
    """``A, B, C, D`` of docs/model.md eqs. (E1)-(E4) and (O1), whole-airframe form."""
    qs = 0.5 * n["rho"] * n["V"] ** 2 * n["wing_area"]
    hb = n["span"] / (2 * n["V"])
    xm, zm, b = n.get("moment_reference_x", 0.0), n.get("moment_reference_z", 0.0), n["span"]
    # coefficient per [beta, p, r] and per [da, dr], moments moved from the reference to the CG
    cy = np.array([n["Cy_beta"], n["Cy_p"] * hb, n["Cy_r"] * hb])
    cy_u = np.array([n["Cy_da"], n["Cy_dr"]])
    cl = np.array([n["Cl_beta"], n["Cl_p"] * hb, n["Cl_r"] * hb]) - zm / b * cy
    cn = np.array([n["Cn_beta"], n["Cn_p"] * hb, n["Cn_r"] * hb]) + xm / b * cy
    cl_u = np.array([n["Cl_da"], n["Cl_dr"]]) - zm / b * cy_u
    cn_u = np.array([n["Cn_da"], n["Cn_dr"]]) + xm / b * cy_u
    # [Ix -Ixz; -Ixz Iz] [p'; r'] = qSb [Cl; Cn]
    inertia = np.array([[n["Ix"], -n["Ixz"]], [-n["Ixz"], n["Iz"]]])
    moments = np.linalg.solve(inertia, qs * b * np.vstack([np.append(cl, 0.0), np.append(cn, 0.0)]))
    moments_u = np.linalg.solve(inertia, qs * b * np.vstack([cl_u, cn_u]))
    a0, t0 = n["alpha0"], n["theta0"]
    side = qs / (n["mass"] * n["V"]) * np.append(cy, 0.0)
    A = np.vstack([
        side + [0.0, np.sin(a0), -np.cos(a0), G_IMPERIAL * np.cos(t0) / n["V"]],
        moments,
        [0.0, 1.0, np.tan(t0), 0.0],
    ])  # fmt: skip
    B = np.vstack([qs / (n["mass"] * n["V"]) * cy_u, moments_u, [0.0, 0.0]])
    # ay = Y / m + x_s r' - z_s p'
    ay = n["V"] * side + n["sensor_x"] * A[2] - n["sensor_z"] * A[1]
    ay_u = qs / n["mass"] * cy_u + n["sensor_x"] * B[2] - n["sensor_z"] * B[1]
    C = np.vstack([np.eye(4), ay])
    D = np.vstack([np.zeros((4, 2)), ay_u])
    return A, B, C, D
