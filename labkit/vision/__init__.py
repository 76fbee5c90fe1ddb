"""Vision for both papers' robots: cameras, a synthetic worktable, calibration, detection, localisation.

What a robot does with what the camera sees (pick-and-place, visual servoing, the simulated SCARA)
is a course scenario: :mod:`labkit.cells`.

Core dependencies only (numpy, scipy, OpenCV); plotting lives in the notebooks.
"""

from labkit.vision.board import board_points, find_board
from labkit.vision.calibration import (CameraCalibration, ScaleCalibration, calibrate_camera, load_calibration,
                                       save_calibration)
from labkit.vision.camera import CameraModel, metres_per_pixel, scara_camera
from labkit.vision.colour import (band_masks, channel_histograms, colour_mask, detect_marker, marker_thresholds,
                                  to_space)
from labkit.vision.detection import (Blob, area_opening, detect_parts, detection_stages, fill_holes, find_blobs,
                                     gradient_magnitude, sobel_edges, threshold_edges, work_mask)
from labkit.vision.grasp import ACTIONS, GraspRect, adjustment_actions, apply_actions, grasp_rectangle
from labkit.vision.localisation import (box_centre, camera_to_robot, fit_camera_distance, fov_focal, fov_length,
                                        one_camera_locate, one_camera_offset, pinhole_focal, pinhole_locate,
                                        pixel_to_camera, project_box, two_camera_locate)
from labkit.vision.noise import estimate_noise, presmoothing
from labkit.vision.parts import Part, render_part
from labkit.vision.scene import Box, Checkerboard, Marker, Scene, calibration_scene, calibration_views, worktable
from labkit.vision.sources import (CameraSource, ImageFolder, OpenCVCamera, PiCamera, SyntheticCamera, VideoFile,
                                   libcamera_cameras, open_camera)

__all__ = [
    "board_points", "find_board",
    "CameraCalibration", "ScaleCalibration", "calibrate_camera", "load_calibration", "save_calibration",
    "CameraModel", "scara_camera", "metres_per_pixel",
    "band_masks", "channel_histograms", "colour_mask", "detect_marker", "marker_thresholds", "to_space",
    "Blob", "area_opening", "detect_parts", "detection_stages", "fill_holes", "find_blobs", "gradient_magnitude",
    "sobel_edges", "threshold_edges", "work_mask",
    "ACTIONS", "GraspRect", "adjustment_actions", "apply_actions", "grasp_rectangle",
    "box_centre", "camera_to_robot", "fit_camera_distance", "fov_focal", "fov_length", "one_camera_locate",
    "one_camera_offset", "pinhole_focal", "pinhole_locate", "pixel_to_camera", "project_box", "two_camera_locate",
    "estimate_noise", "presmoothing",
    "Part", "render_part",
    "Box", "Checkerboard", "Marker", "Scene", "calibration_scene", "calibration_views", "worktable",
    "CameraSource", "ImageFolder", "OpenCVCamera", "PiCamera", "SyntheticCamera", "VideoFile", "libcamera_cameras",
    "open_camera",
]
