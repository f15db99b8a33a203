"""Closed-form solutions the controller tests compare against."""

import numpy as np
from scipy.linalg import expm


def second_order_response(y0, yd0, kp, kd, t):
    """y(t) of y'' + kd y' + kp y = 0 from (y0, yd0): eq. (53) and (59) of the paper."""
    A = np.array([[0.0, 1.0], [-kp, -kd]])
    return np.array([(expm(A * tk) @ [y0, yd0])[0] for tk in t])
