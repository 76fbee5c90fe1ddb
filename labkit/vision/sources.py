"""Camera sources behind one interface: an OpenCV device, a folder of images or a video file, a synthetic camera.

Every source has ``read()`` -> BGR ``uint8`` (H, W, 3), iteration over frames,
``close()`` and use as a context manager. :func:`open_camera` picks the source from
what it is given. A camera that is not there raises :class:`HardwareError` whose
message points to :class:`SyntheticCamera`.
"""

from pathlib import Path

import numpy as np

from labkit.errors import HardwareError, InputError

__all__ = ["CameraSource", "OpenCVCamera", "ImageFolder", "VideoFile", "SyntheticCamera", "open_camera"]

IMAGE_EXTS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
VIDEO_EXTS = (".mp4", ".avi", ".mov", ".mkv", ".mjpeg", ".webm")
_NO_CAMERA_HINT = ("; to work without a camera use labkit.vision.SyntheticCamera(labkit.vision.scene.worktable()) "
                   "or open_camera('synthetic')")


class CameraSource:
    """Base class: subclasses implement ``_read()`` returning a frame or None at the end."""

    def read(self):
        """The next frame, BGR uint8 (H, W, 3). Raises :class:`HardwareError` when none can be read."""
        frame = self._read()
        if frame is None:
            raise HardwareError(f"{self!r} delivered no frame (end of stream or camera unplugged)")
        return frame

    def __iter__(self):
        while True:
            frame = self._read()
            if frame is None:
                return
            yield frame

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class OpenCVCamera(CameraSource):
    """A camera through ``cv2.VideoCapture``: a device index (0 = first USB camera) or a device path.

    ``size`` (width, height) asks the driver for a resolution (640x480 by default, as both papers).
    """

    def __init__(self, device=0, size=(640, 480)):
        import cv2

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

    def read(self):
        frame = self._read()
        if frame is None:
            raise HardwareError(f"camera {self.device!r} opened but returned no frame{_NO_CAMERA_HINT}")
        return frame

    def close(self):
        self._cap.release()


class ImageFolder(CameraSource):
    """Frames from the image files of a folder, in name order; ``loop=True`` starts over at the end."""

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
        import cv2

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
    """Frames of a video file (``cv2.VideoCapture`` on a path)."""

    def __init__(self, path):
        p = Path(path)
        if not p.is_file():
            raise HardwareError(f"video file {p} does not exist{_NO_CAMERA_HINT}")
        super().__init__(str(p), size=None)

    def __repr__(self):
        return f"VideoFile({self.device!r})"

    def read(self):
        return CameraSource.read(self)


class SyntheticCamera(CameraSource):
    """Renders a :class:`~labkit.vision.scene.Scene` through a :class:`~labkit.vision.camera.CameraModel`.

    Every ``read()`` renders the scene as it is now (parts moved by a robot show up
    moved); ``render_options`` go to :meth:`Scene.render` (noise, blur, lighting ...).
    Frame k uses noise seed ``seed + k``. ``last_truth`` holds the last frame's ground truth.
    """

    def __init__(self, scene=None, camera=None, seed=0, **render_options):
        from labkit.vision.camera import scara_camera
        from labkit.vision.scene import worktable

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
    """A camera source from ``source``: an int or "/dev/video*" (device), a folder, a video file,
    a :class:`Scene` or the string "synthetic".
    """
    from labkit.vision.scene import Scene

    if isinstance(source, Scene):
        return SyntheticCamera(source, **kwargs)
    if isinstance(source, (int, np.integer)) and not isinstance(source, bool):
        return OpenCVCamera(int(source), **kwargs)
    if isinstance(source, (str, Path)):
        s = str(source)
        if s == "synthetic":
            return SyntheticCamera(**kwargs)
        if s.startswith("/dev/video"):
            return OpenCVCamera(s, **kwargs)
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
