"""MODEL.md's numbers, typed once for every test that checks the service against them: the
seed's Navion (Table 1 and text) and the reference table of an independent implementation."""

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
