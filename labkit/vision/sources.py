"""Camera sources behind one interface: an OpenCV device, the Pi camera (picamera2), a folder of images or a
video file, a synthetic camera.

Every source has ``read()`` -> BGR ``uint8`` (H, W, 3), iteration over frames,
``close()`` and use as a context manager. :func:`open_camera` picks the source from
what it is given. A camera that is not there raises :class:`HardwareError` whose
message points to :class:`SyntheticCamera`.

A camera index goes to :class:`PiCamera` when picamera2 is importable and
libcamera lists a camera with that number (the Raspberry Pi camera module on
Raspberry Pi OS Bookworm is a libcamera device that ``cv2.VideoCapture`` does
not open), else to :class:`OpenCVCamera` (USB cameras, V4L2).
"""

import importlib.util
from pathlib import Path

import cv2
import numpy as np

from labkit.errors import HardwareError, InputError
from labkit.vision.camera import scara_camera
from labkit.vision.scene import Scene, worktable

__all__ = ["CameraSource", "OpenCVCamera", "PiCamera", "ImageFolder", "VideoFile", "SyntheticCamera", "open_camera",
           "libcamera_cameras"]

IMAGE_EXTS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
VIDEO_EXTS = (".mp4", ".avi", ".mov", ".mkv", ".mjpeg", ".webm")
_NO_CAMERA_HINT = ("; to work without a camera use labkit.vision.SyntheticCamera(labkit.vision.scene.worktable()) "
                   "or open_camera('synthetic')")


class CameraSource:
    """Base class of the camera sources: a subclass implements ``_read()``, returning a frame or None at the end.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.vision import CameraSource
    >>> class Grey(CameraSource):                 # two grey frames, then the end of the stream
    ...     def __init__(self):
    ...         self.left = 2
    ...     def _read(self):
    ...         self.left -= 1
    ...         return np.full((48, 64, 3), 128, np.uint8) if self.left >= 0 else None
    >>> with Grey() as cam:
    ...     print([frame.shape for frame in cam])
    [(48, 64, 3), (48, 64, 3)]
    """

    def read(self):
        """The next BGR frame (H, W, 3) uint8.

        At the end of the stream or with the camera unplugged it raises :class:`~labkit.errors.HardwareError`;
        a live camera's message says how to work without one.
        """
        frame = self._read()
        if frame is None:
            raise HardwareError(self._no_frame())
        return frame

    def _no_frame(self):
        """What :meth:`read` says when ``_read()`` gave nothing (a live camera adds how to work without one)."""
        return f"{self!r} delivered no frame (end of stream or camera unplugged)"

    def __iter__(self):
        while True:
            frame = self._read()
            if frame is None:
                return
            yield frame

    def close(self):
        """Release the camera or file (a no-op for sources that hold nothing)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class OpenCVCamera(CameraSource):
    """A camera through ``cv2.VideoCapture``: a device index (0 = first USB camera), a device path, or anything it
    opens.

    Parameters
    ----------
    device : int or str
        e.g. 0 or "/dev/video0".
    size : (width, height) or None
        Resolution asked of the driver (640x480, as both papers); None keeps the driver's.

    Examples
    --------
    >>> import cv2
    >>> import numpy as np
    >>> out = cv2.VideoWriter("clip.avi", cv2.VideoWriter_fourcc(*"MJPG"), 10, (64, 48))
    >>> for k in range(3):                                  # a 3-frame, 64 x 48 px video
    ...     _ = out.write(np.full((48, 64, 3), 40 * k, np.uint8))
    >>> out.release()
    >>> from labkit.vision import OpenCVCamera
    >>> with OpenCVCamera("clip.avi", size=None) as cam:   # a real camera: OpenCVCamera(0)
    ...     print(cam.read().shape)
    (48, 64, 3)
    """

    def __init__(self, device=0, size=(640, 480)):
        self.device = device
        self._cap = cv2.VideoCapture(device)
        if not self._cap.isOpened():
            self._cap.release()
            raise HardwareError(f"no camera at {device!r} (cv2.VideoCapture could not open it){_NO_CAMERA_HINT}")
        if size:
            self._cap.set(cv2.CAP_PROP_FRAME_WIDTH, size[0])
            self._cap.set(cv2.CAP_PROP_FRAME_HEIGHT, size[1])

    def __repr__(self):
        return f"OpenCVCamera({self.device!r})"

    def _read(self):
        ok, frame = self._cap.read()
        return frame if ok else None

    def _no_frame(self):
        return f"camera {self.device!r} opened but returned no frame{_NO_CAMERA_HINT}"

    def close(self):
        """Release the capture device."""
        self._cap.release()


def libcamera_cameras():
    """The cameras libcamera lists (``Picamera2.global_camera_info()``), or [].

    [] too when picamera2 is not installed (``sudo apt install python3-picamera2`` on Raspberry Pi OS)
    or fails to load; picamera2 is imported only here and in :class:`PiCamera`.

    Returns
    -------
    list of dict
        One per camera ("Model", "Id", ...); the index is the camera number.

    Examples
    --------
    >>> from labkit.vision import libcamera_cameras
    >>> libcamera_cameras()                        # [] on a laptop; on a Pi e.g. [{'Model': 'imx708', ...}]
    [...]
    """
    if importlib.util.find_spec("picamera2") is None:
        return []
    try:
        from picamera2 import Picamera2  # lazy: picamera2 (Raspberry Pi OS apt package)

        return [dict(c) for c in Picamera2.global_camera_info()]
    except Exception:  # noqa: BLE001 - a broken libcamera stack means "no libcamera camera", VideoCapture next
        return []


class PiCamera(CameraSource):
    """A libcamera camera (the Raspberry Pi camera module) through picamera2.

    Configured with ``create_video_configuration(main={"format": "RGB888", "size": size})`` and read
    with ``capture_array("main")``. libcamera's "RGB888" stores each pixel as B, G, R bytes (the
    picamera2 manual's table of formats), OpenCV's BGR, so frames pass unchanged; a 4-channel frame
    (XRGB8888) loses its padding byte.

    Parameters
    ----------
    camera : int
        libcamera camera number (:func:`libcamera_cameras`).
    size : (width, height)
        Resolution of the main stream.

    Examples
    --------
    >>> from labkit.vision import PiCamera, SyntheticCamera, libcamera_cameras, worktable
    >>> cam = PiCamera(0) if libcamera_cameras() else SyntheticCamera(worktable(2, seed=0), supersample=1)
    >>> with cam:                                  # the Pi's camera module when there is one
    ...     frame = cam.read()
    >>> frame.shape, frame.dtype
    ((480, 640, 3), dtype('uint8'))
    """

    def __init__(self, camera=0, size=(640, 480)):
        from picamera2 import Picamera2  # lazy: picamera2 (Raspberry Pi OS apt package)

        self.device = int(camera)
        self.size = (int(size[0]), int(size[1])) if size else (640, 480)
        try:
            self._cam = Picamera2(self.device)
        except Exception as exc:  # noqa: BLE001 - IndexError / RuntimeError from libcamera
            raise HardwareError(f"no libcamera camera {self.device} (picamera2: {type(exc).__name__}: {exc})"
                                f"{_NO_CAMERA_HINT}") from exc
        try:
            self._cam.configure(self._cam.create_video_configuration(main={"format": "RGB888", "size": self.size}))
            self._cam.start()
        except BaseException:
            self._cam.close()
            raise

    def __repr__(self):
        return f"PiCamera({self.device})"

    def _read(self):
        frame = np.asarray(self._cam.capture_array("main"))
        if frame.ndim != 3 or frame.shape[2] not in (3, 4):
            raise HardwareError(f"{self!r}: capture_array gave shape {frame.shape}, expected (H, W, 3) "
                                "(is the main stream RGB888?)")
        return np.ascontiguousarray(frame[:, :, :3], dtype=np.uint8)

    def _no_frame(self):
        return f"{self!r} returned no frame{_NO_CAMERA_HINT}"

    def close(self):
        """Stop the camera and release it."""
        try:
            self._cam.stop()
        finally:
            self._cam.close()


def _camera(index, **kwargs):
    """:class:`PiCamera` when libcamera lists camera ``index``, else :class:`OpenCVCamera`."""
    if index < len(libcamera_cameras()):
        return PiCamera(index, **kwargs)
    return OpenCVCamera(index, **kwargs)


class ImageFolder(CameraSource):
    """Frames from the image files of a folder, in name order.

    Parameters
    ----------
    path : str or Path
        The folder.
    pattern : str
        Glob pattern of the file names (only image files count).
    loop : bool
        Start over at the end instead of stopping.

    Examples
    --------
    >>> import os
    >>> import cv2
    >>> import numpy as np
    >>> from labkit.vision import ImageFolder
    >>> os.makedirs("frames")
    >>> for k in range(2):
    ...     _ = cv2.imwrite(f"frames/{k:03d}.png", np.full((48, 64, 3), 100 + k, np.uint8))
    >>> folder = ImageFolder("frames")
    >>> folder, [int(frame[0, 0, 0]) for frame in folder]
    (ImageFolder('frames', 2 images), [100, 101])
    """

    def __init__(self, path, pattern="*", loop=False):
        self.path = Path(path)
        if not self.path.is_dir():
            raise HardwareError(f"image folder {self.path} does not exist{_NO_CAMERA_HINT}")
        self.files = sorted(p for p in self.path.glob(pattern) if p.suffix.lower() in IMAGE_EXTS)
        if not self.files:
            raise InputError(f"{self.path} holds no images ({', '.join(IMAGE_EXTS)})")
        self.loop = loop
        self._i = 0

    def __repr__(self):
        return f"ImageFolder({str(self.path)!r}, {len(self.files)} images)"

    def __len__(self):
        return len(self.files)

    def _read(self):
        if self._i >= len(self.files):
            if not self.loop:
                return None
            self._i = 0
        f = self.files[self._i]
        self._i += 1
        img = cv2.imread(str(f), cv2.IMREAD_COLOR)
        if img is None:
            raise InputError(f"{f} could not be read as an image")
        return img


class VideoFile(OpenCVCamera):
    """Frames of a video file (``cv2.VideoCapture`` on a path that must exist).

    Parameters
    ----------
    path : str or Path
        The video file.

    Examples
    --------
    >>> import cv2
    >>> import numpy as np
    >>> out = cv2.VideoWriter("clip.avi", cv2.VideoWriter_fourcc(*"MJPG"), 10, (64, 48))
    >>> for k in range(3):
    ...     _ = out.write(np.full((48, 64, 3), 40 * k, np.uint8))
    >>> out.release()
    >>> from labkit.vision import VideoFile
    >>> with VideoFile("clip.avi") as video:
    ...     print(len(list(video)), "frames")
    3 frames
    """

    def __init__(self, path):
        p = Path(path)
        if not p.is_file():
            raise HardwareError(f"video file {p} does not exist{_NO_CAMERA_HINT}")
        super().__init__(str(p), size=None)

    def __repr__(self):
        return f"VideoFile({self.device!r})"

    _no_frame = CameraSource._no_frame  # the end of a file is not a missing camera


class SyntheticCamera(CameraSource):
    """Renders a :class:`~labkit.vision.scene.Scene` through a :class:`~labkit.vision.camera.CameraModel` at every
    ``read()``.

    The scene is rendered as it is now (parts a robot moved show up moved); frame k uses noise seed
    ``seed + k`` (None: fresh noise), and ``last_truth`` holds the last frame's ground truth.

    Parameters
    ----------
    scene : Scene, optional
        Default :func:`~labkit.vision.scene.worktable`.
    camera : CameraModel, optional
        Default :func:`~labkit.vision.camera.scara_camera`.
    seed : int or None
        Noise seed of the first frame.
    **render_options
        Passed to :meth:`Scene.render` (``noise``, ``blur``, ``lighting``, ``supersample`` ...).

    Examples
    --------
    >>> from labkit.vision import SyntheticCamera, worktable
    >>> cam = SyntheticCamera(worktable(3, seed=0), noise=2.0, supersample=1)
    >>> frame = cam.read()
    >>> frame.shape, cam.frames, cam.last_truth.part_pixels().shape   # and where the 3 parts really are
    ((480, 640, 3), 1, (3, 2))
    """

    def __init__(self, scene=None, camera=None, seed=0, **render_options):

        self.scene = worktable() if scene is None else scene
        self.camera = scara_camera() if camera is None else camera
        self.seed = seed
        self.options = render_options
        self.frames = 0
        self.last_truth = None

    def __repr__(self):
        return f"SyntheticCamera({self.scene!r}, {self.camera!r})"

    def _read(self):
        seed = None if self.seed is None else self.seed + self.frames
        img, self.last_truth = self.scene.render(self.camera, seed=seed, **self.options)
        self.frames += 1
        return img


def open_camera(source=0, **kwargs):
    """A camera source chosen by what ``source`` is (the module docstring says which a camera index gets).

    Parameters
    ----------
    source : int, str, Path or Scene
        An int (:class:`PiCamera` or :class:`OpenCVCamera`), "/dev/video*" (OpenCV), "picamera" or
        "picamera:N", a folder or an image file (:class:`ImageFolder`), a video file
        (:class:`VideoFile`), a :class:`Scene` or "synthetic" (:class:`SyntheticCamera`).
    **kwargs
        Passed to the source's constructor (e.g. ``size``, or ``Scene.render`` options).

    Returns
    -------
    CameraSource

    Examples
    --------
    >>> from labkit.vision import open_camera, worktable
    >>> with open_camera(worktable(2, seed=0), supersample=1) as cam:   # a Scene: a SyntheticCamera
    ...     print(type(cam).__name__, cam.read().shape)
    SyntheticCamera (480, 640, 3)
    >>> open_camera("no_such_folder/")
    Traceback (most recent call last):
    ...
    labkit.errors.HardwareError: 'no_such_folder/' is neither a camera device, a folder of images nor a video file; ...
    """
    if isinstance(source, Scene):
        return SyntheticCamera(source, **kwargs)
    if isinstance(source, (int, np.integer)) and not isinstance(source, bool):
        return _camera(int(source), **kwargs)
    if isinstance(source, (str, Path)):
        s = str(source)
        if s == "synthetic":
            return SyntheticCamera(**kwargs)
        if s.startswith("/dev/video"):
            return OpenCVCamera(s, **kwargs)
        if s == "picamera" or s.startswith("picamera:"):
            n = s.partition(":")[2] or "0"
            if not n.isdigit():
                raise InputError(f"{s!r}: write 'picamera' or 'picamera:N' with N a camera number (0, 1, ...)")
            return PiCamera(int(n), **kwargs)
        p = Path(s)
        if p.is_dir():
            return ImageFolder(p, **kwargs)
        if p.suffix.lower() in VIDEO_EXTS:
            return VideoFile(p)
        if p.suffix.lower() in IMAGE_EXTS:
            if not p.is_file():
                raise HardwareError(f"image {p} does not exist{_NO_CAMERA_HINT}")
            return ImageFolder(p.parent, pattern=p.name)
        raise HardwareError(f"{s!r} is neither a camera device, a folder of images nor a video file{_NO_CAMERA_HINT}")
    raise InputError(f"cannot open a camera from {type(source).__name__}; give a device index, a path, "
                     "a Scene or 'synthetic'")
