"""Type stubs of the compiled local-planner kernels (see _rollout.pyx)."""

import numpy as np

def footprint_cost(cost: np.ndarray, origin_x: float, origin_y: float, resolution: float,
                   footprint: np.ndarray, x: float, y: float, th: float) -> float: ...
def score_trajectory(cost: np.ndarray, path_dist: np.ndarray, goal_dist: np.ndarray,
                     origin_x: float, origin_y: float, resolution: float, footprint: np.ndarray,
                     scoring: tuple[float, ...], x: float, y: float, th: float, vx: float,
                     vth: float, vx_samp: float, vth_samp: float
                     ) -> tuple[float, float, float, float]: ...
def create_trajectories(cost: np.ndarray, path_dist: np.ndarray, goal_dist: np.ndarray,
                        origin_x: float, origin_y: float, resolution: float,
                        footprint: np.ndarray, scoring: tuple[float, ...], x: float, y: float,
                        th: float, vx: float, vth: float, min_vel_x: float, max_vel_x: float,
                        min_vel_theta: float, max_vel_theta: float, vx_samples: int,
                        vtheta_samples: int, min_in_place_vel_theta: float,
                        heading_lookahead: float, escaping: bool, stuck_left: bool,
                        stuck_right: bool, box_max: np.ndarray | None = None
                        ) -> tuple[float, float, float]: ...
def target_distance(cost: np.ndarray, within_robot: np.ndarray, seeds: np.ndarray,
                    out: np.ndarray) -> None: ...
def inflate(obstacles: np.ndarray, cost_by_d2: np.ndarray, out: np.ndarray) -> None: ...
def update_obstacles(obstacles: np.ndarray, origin_x: float, origin_y: float, resolution: float,
                     sensor_x: float, sensor_y: float, points: np.ndarray, obstacle_range: float,
                     raytrace_range: float) -> None: ...
def polygon_cells(rows: int, cols: int, corners: np.ndarray) -> np.ndarray: ...
def box_max(cost: np.ndarray, h: int, out: np.ndarray) -> None: ...
