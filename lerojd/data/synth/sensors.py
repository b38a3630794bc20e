"""The mini-VoD sensor rig: mounting poses, camera intrinsics, the 64-beam lidar and the imaging radar.

Ego frame: x forward, y left, z up, origin on the ground straight below the lidar. The rig copies the
VoD vehicle (docs/vod.md, section 3): a roof lidar 1.8 m above the ground, the
radar behind the front bumper about 2.5 m ahead of the lidar and 0.94 m lower (the release's hard-coded
lidar-radar shift is x +2.5065, y +0.2025, z -0.9356), a camera behind the windscreen with VoD's
intrinsics (fx = fy = 1495.47 px, cx = 961.27 px, cy = 624.90 px, 1936 x 1216 image, R0 = identity).
Lidar and radar carry small mounting rotations, as real calibrations do. The camera is turned against the
ego frame as VoD's camera is against its lidar (yaw -0.354, pitch -6.812, roll -0.872 deg: fitted to the
rotation of VoD's lidar calibration to 5e-8), 1.30 m above the ground as VoD's poses place it; so upright
objects are not upright in the KITTI camera frame, and the labels define boxes as VoD does, upright in the
lidar frame (lerojd/data/boxes.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lerojd.data.calib import SensorCalib

FX = FY = 1495.468  # camera focal length, px
CX, CY = 961.272, 624.897  # principal point, px

# sensor axes (x forward, y left, z up) -> camera axes (x right, y down, z forward)
SENSOR_TO_CAMERA_AXES = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
# the camera's mounting (yaw, pitch, roll) in rad: VoD's camera against its lidar (module docstring)
CAMERA_ANGLES = tuple(np.deg2rad([-0.354, -6.812, -0.872]))


def rotation(yaw: float, pitch: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """3x3 rotation Rz(yaw) @ Ry(pitch) @ Rx(roll), angles in rad."""
    cy, sy, cp, sp, cr, sr = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch), np.cos(roll), np.sin(roll)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def pose(xyz, yaw: float = 0.0, pitch: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """4x4 transform that places a frame at `xyz` (m) with the given yaw / pitch / roll (rad)."""
    T = np.eye(4)
    T[:3, :3] = rotation(yaw, pitch, roll)
    T[:3, 3] = xyz
    return T


def camera_matrix() -> np.ndarray:
    """P2, 3x4: VoD's camera intrinsics, no baseline term."""
    return np.array([[FX, 0.0, CX, 0.0], [0.0, FY, CY, 0.0], [0.0, 0.0, 1.0, 0.0]])


@dataclass(frozen=True)
class Rig:
    """Mounting poses of the sensors in the ego frame, 4x4 `T_ego_sensor` (p_ego = T @ p_sensor)."""

    T_ego_lidar: np.ndarray = field(default_factory=lambda: pose(
        [0.0, 0.0, 1.80], yaw=np.deg2rad(0.25), pitch=np.deg2rad(-0.15), roll=np.deg2rad(0.10)))
    T_ego_radar: np.ndarray = field(default_factory=lambda: pose(
        [2.51, 0.20, 0.86], yaw=np.deg2rad(-0.60), pitch=np.deg2rad(0.10), roll=np.deg2rad(0.15)))
    # camera-axes frame: the rotation maps camera axes into the ego frame (camera z = ego x, ...)
    T_ego_cam: np.ndarray = field(default_factory=lambda: _camera_pose([0.45, 0.0, 1.30], *CAMERA_ANGLES))

    @property
    def T_cam_ego(self) -> np.ndarray:
        return np.linalg.inv(self.T_ego_cam)

    def calib(self, sensor: str) -> SensorCalib:
        """The calib file content of `sensor` ("lidar" or "radar"): Tr_velo_to_cam maps it to the camera."""
        T_ego_sensor = {"lidar": self.T_ego_lidar, "radar": self.T_ego_radar}[sensor]
        return SensorCalib(P2=camera_matrix(), R0=np.eye(3), Tr_velo_to_cam=self.T_cam_ego @ T_ego_sensor)


def _camera_pose(xyz, yaw: float = 0.0, pitch: float = 0.0, roll: float = 0.0) -> np.ndarray:
    T = np.eye(4)
    # columns: camera x, y, z axes written in ego coordinates, after the mounting rotation
    T[:3, :3] = rotation(yaw, pitch, roll) @ SENSOR_TO_CAMERA_AXES.T
    T[:3, 3] = xyz
    return T


# Ground height in the radar frame (m): the radar is mounted level to within 0.15 deg, so the flat ground
# lies at minus its mounting height, within 0.1 m out to 50 m. Objects stand on it (pedestrians on the
# 0.12 m sidewalk, scene.SIDEWALK_HEIGHT).
GROUND_Z_RADAR = -float(Rig().T_ego_radar[2, 3])


def hdl64_elevations_deg() -> np.ndarray:
    """(64,) beam elevations in degrees, descending: HDL-64E layout, an upper block of 32 beams from
    +2.0 to -8.33 deg (about 1/3 deg apart) and a lower block of 32 from -8.83 to -24.33 deg (1/2 deg)."""
    return np.concatenate([np.linspace(2.0, -8.33, 32), np.linspace(-8.83, -24.33, 32)])


@dataclass(frozen=True)
class LidarSpec:
    """Simulated 64-beam spinning lidar. VoD's HDL-64 sweeps 360 deg; by default only the forward half is
    simulated, which holds everything the pipeline uses (the radar-view crop 0 < x < 52.2 m, |y| < 25.6 m,
    the camera's +-33 deg and the radar's +-60 deg fields of view) at half the time and disk space."""

    azimuth_fov_deg: float = 180.0  # horizontal sector centred on the lidar's x axis; 360 for a full sweep
    azimuth_step_deg: float = 0.3  # horizontal resolution; the HDL-64E fires every ~0.17 deg
    max_range: float = 100.0  # m, returns beyond are lost
    min_range: float = 2.0  # m, closer returns (the ego's own roof and bonnet) are dropped
    range_sigma: float = 0.02  # m, range noise (1 sigma)
    dropout: float = 0.02  # base probability that a return is lost
    # lidar link budget (lidar.return_probability): a surface of effective reflectance 0.35 returns half of its
    # beams at 50 m, a pale one (0.6) 70 %; dark cars and clothes thin out past 30 m, as in VoD's HDL-64 clouds
    half_reflectance: float = 0.35
    half_range: float = 50.0  # m
    crown_porosity: float = 0.55  # probability that a ray passes through a tree crown

    @property
    def elevations(self) -> np.ndarray:
        return np.deg2rad(hdl64_elevations_deg())

    @property
    def n_azimuth(self) -> int:
        return int(round(self.azimuth_fov_deg / self.azimuth_step_deg))

    @property
    def full_circle(self) -> bool:
        return self.azimuth_fov_deg >= 360.0


@dataclass(frozen=True)
class RadarSpec:
    """Simulated 3+1D imaging radar (ZF FRGen21 in VoD: ~13 Hz, 5 scans accumulated)."""

    n_scans: int = 5  # scans accumulated into radar_5frames (time 0, -1, ... -4)
    scan_period: float = 1.0 / 13.0  # s between scans
    fov_azimuth_deg: float = 60.0  # half field of view in azimuth
    fov_elevation_deg: float = 15.0  # half field of view in elevation
    max_range: float = 60.0  # m
    min_range: float = 1.0  # m
    # radar equation and CFAR (radar.snr_db, radar.detection_probability): a 1 m^2 target at 10 m on boresight
    # gives 34 dB; detections need 13 dB (a CFAR threshold for a false-alarm rate near 1e-6, Skolnik's
    # Radar Handbook); the two-way antenna gain is 3 dB down at 40 deg off boresight
    snr_1m2_at_10m_db: float = 34.0
    cfar_threshold_db: float = 13.0
    gain_3db_azimuth_deg: float = 40.0
    occlusion_loss_db: float = 15.0  # a centre hidden from the lidar (multipath and diffraction still reach it)
    # resolution cells (radar.merge_cells) and angle accuracy (radar.angle_sigma): the order of magnitude of a
    # 77 GHz imaging radar such as VoD's ZF FRGen21 (docs/vod.md, section 8), not its calibration
    range_resolution: float = 0.2  # m
    azimuth_resolution_deg: float = 1.5
    elevation_resolution_deg: float = 3.0
    range_sigma: float = 0.05  # m
    azimuth_sigma_deg: float = 0.5  # calibration floor of the azimuth error (1 sigma)
    elevation_sigma_deg: float = 1.5  # elevation is the imaging radar's weakest axis
    rcs_sigma_db: float = 1.0  # error of the RCS estimate
    velocity_sigma: float = 0.05  # m/s on v_r
    false_alarms_per_scan: float = 20.0  # mean clutter / ghost detections per scan, uniform over the view
    facade_ghosts_per_scan: float = 10.0  # mean multipath ghosts near the facades in view
