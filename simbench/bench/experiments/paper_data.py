"""Numbers published in the paper (Xue et al.), transcribed once, in the paper's units (cm).

Table II: raw and rectified depths of seven benchmark depths, three samples each.
Table IV: rectified depths with the boat pitched by beta = -5 and +5 degrees.
"""

import numpy as np

CAMERA_HEIGHT_CM = 8.5
N_WATER = 1.33
STATED_RANGE_CM = (41.8, 82.9)
BENCHMARK_CM = np.array([11.0, 14.0, 17.0, 20.0, 21.0, 29.0, 38.0])

TABLE2_RAW_CM = np.array([
    [1.9, 2.4, 2.0], [3.4, 3.2, 3.2], [6.9, 3.7, 6.3], [5.3, 5.2, 4.8],
    [6.2, 3.2, 3.3], [5.8, 7.6, 5.5], [16.3, 14.4, 10.8]])
TABLE2_RAW_MEAN_CM = np.array([2.1, 3.27, 5.63, 5.1, 4.23, 6.3, 13.83])
TABLE2_RAW_STD_CM = np.array([0.26, 0.12, 1.7, 0.26, 1.7, 1.14, 2.79])
TABLE2_RAW_RATIO_PCT = np.array([80.91, 76.64, 66.88, 74.50, 79.86, 78.28, 63.61])

TABLE2_RECT_CM = np.array([
    [11.4, 12.9, 11.8], [14.4, 13.6, 14.6], [21.4, 16.6, 17.7], [25.8, 22.9, 24.1],
    [20.5, 19.6, 20.8], [22.8, 26.8, 18.7], [51.7, 44.4, 37.5]])
TABLE2_RECT_MEAN_CM = np.array([12.03, 14.2, 18.57, 24.27, 20.3, 22.77, 44.53])
TABLE2_RECT_STD_CM = np.array([0.78, 0.53, 2.51, 1.46, 0.62, 4.05, 7.1])
TABLE2_RECT_RATIO_PCT = np.array([9.36, 1.43, 9.24, 21.35, 3.33, 21.48, 17.18])

ABSTRACT_RAW_RATIO_PCT = 74.38
ABSTRACT_RECT_RATIO_PCT = 8.94
ABSTRACT_IMPROVEMENT_PCT = 65.44

TABLE4_CM = {
    -5: np.array([
        [11.32, 12.8, 11.72], [14.27, 13.47, 14.51], [21.17, 16.45, 17.5],
        [25.62, 22.72, 23.95], [20.3, 19.48, 20.67], [22.62, 26.58, 18.51],
        [51.4, 44.11, 37.22]]),
    5: np.array([
        [11.55, 13.09, 11.96], [14.62, 13.81, 14.85], [21.7, 16.83, 17.98],
        [26.1, 23.19, 24.4], [20.81, 19.83, 21.03], [23.12, 27.15, 18.99],
        [52.18, 44.85, 37.89]]),
}
TABLE4_MEAN_ERROR_CM = {
    -5: np.array([-0.08, -0.12, -0.2, -0.17, -0.15, -0.2, -0.29]),
    5: np.array([0.17, 0.23, 0.27, 0.29, 0.26, 0.32, 0.44]),
}

# Section V-D case study (Obj_1) and Section IV-B / V-C constants.
OBJ1 = {"benchmark_cm": 21.0, "raw_cm": 4.23, "rectified_cm": 20.3, "heave_range_cm": 1.38,
        "draft_change_cm": 3.57, "draft_cm": 6.5, "safety_coefficient": 2.0}
USV_LENGTH_M, USV_WIDTH_M, USV_DRAFT_M = 0.82, 0.52, 0.065
FIG10 = {"h_cm": 8.5, "apparent_depth_cm": 15.0, "range_cm": 70.0, "beta_deg": (1, 30)}
