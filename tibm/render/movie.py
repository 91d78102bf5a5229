"""Movies and frame files: mp4 (H.264 through imageio's PyAV plugin), GIF (Pillow), PNG frames.

No system ffmpeg is needed: PyAV's wheels carry their own FFmpeg with libx264. H.264 in
yuv420p needs even frame sizes, so frames are padded by one white row or column where needed.
The mp4 is encoded at x264's constant rate factor 18 tuned for still images (MP4_OPTIONS; its
default is 23, untuned). Streamlines are thin dark lines on a near-white field that move a little
from frame to frame, and at the default the encoder keeps parts of them where they were or drops
them (a stray partial streamline in the first frame of a run in plain shear): over the demo's
first five frames (t = 0 to 0.2), 5211 pixels of the axes came back darker than drawn by more
than 25 in luminance where the drawing is light, against 1667 with MP4_OPTIONS, for a movie about
1.5 times the size. The PNG frames (render.formats: png) are exact.
The mp4 is written frame by frame; :meth:`MovieWriter.close` (called from the simulation's
``finally``) finishes it, so a run stopped by the divergence guard or Ctrl-C still leaves a
playable movie, and the PNG frames are on disk as they are drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def pad_even(frame: np.ndarray) -> np.ndarray:
    h, w = frame.shape[:2]
    if h % 2 == 0 and w % 2 == 0:
        return frame
    return np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), constant_values=255)


MP4_OPTIONS = {"crf": "18", "tune": "stillimage"}


class H264Writer:
    """An mp4 of H.264 frames (yuv420p) written through PyAV, frame by frame, with MP4_OPTIONS."""

    def __init__(self, path: Path, fps: int, shape: tuple[int, ...]):
        import av

        self._av = av
        self.container = av.open(str(path), "w")
        self.stream = self.container.add_stream("libx264", rate=int(fps), options=dict(MP4_OPTIONS))
        self.stream.height, self.stream.width = shape[0], shape[1]
        self.stream.pix_fmt = "yuv420p"

    def write_frame(self, frame: np.ndarray) -> None:
        image = self._av.VideoFrame.from_ndarray(np.ascontiguousarray(frame[..., :3], dtype=np.uint8), format="rgb24")
        for packet in self.stream.encode(image):
            self.container.mux(packet)

    def close(self) -> None:
        for packet in self.stream.encode():  # the frames the encoder still holds
            self.container.mux(packet)
        self.container.close()


def write_gif(path: Path, frames: list[np.ndarray], fps: int) -> None:
    """An animated GIF, each frame reduced to its own 256 colours with Floyd-Steinberg
    dithering (a plain palette conversion bands the smooth colour maps)."""
    from PIL import Image

    images = [Image.fromarray(np.ascontiguousarray(f[..., :3])).quantize(
        colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.FLOYDSTEINBERG) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000.0 / fps), loop=0,
                   optimize=False, disposal=1)


class MovieWriter:
    """Appends frames to the requested formats under ``out_dir``: ``<stem>.mp4``, ``<stem>.gif``
    and the folder ``frames_dir`` of PNGs (movie.mp4, movie.gif, frames/ by default)."""

    def __init__(self, out_dir: Path, formats, fps: int, stem: str = "movie", keep: int = 0,
                 frames_dir: str = "frames"):
        """keep: go on with the folder's movie after its first ``keep`` frames (a continued run;
        frames past them, drawn after its checkpoint, are dropped)."""
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.formats, self.fps, self.stem, self.frames_dir = set(formats), int(fps), stem, frames_dir
        self.count = 0
        self._mp4 = None
        self._gif: list[np.ndarray] = []
        self.warnings: list[str] = []
        if "png" in self.formats:
            (self.dir / frames_dir).mkdir(exist_ok=True)
        if keep:
            self._keep(keep)

    def _keep(self, n: int) -> None:
        """Start from the first n frames of the movie already in the folder (mp4 and gif are
        re-encoded with them; PNG frames past n are deleted)."""
        import imageio.v3 as iio

        paths = self.paths
        if "png" in self.formats:
            for extra in sorted(paths["png"].glob("frame_*.png"))[n:]:
                extra.unlink()
        if "gif" in self.formats and paths["gif"].exists():
            try:
                self._gif = list(iio.imread(paths["gif"], index=None)[:n, ..., :3])
            except Exception as exc:  # noqa: BLE001 (any decoder error: the gif starts afresh)
                self.warnings.append(f"{paths['gif'].name} unreadable ({exc}); it holds only the continued frames")
        old = paths["mp4"].with_name(f"{self.stem}.old.mp4")
        if "mp4" in self.formats and (paths["mp4"].exists() or old.exists()):
            if not old.exists():
                paths["mp4"].replace(old)
            try:
                frames = []
                for frame in iio.imiter(old, plugin="pyav"):
                    if len(frames) == n:
                        break
                    frames.append(frame)
            except Exception as exc:  # noqa: BLE001 (a killed run leaves its mp4 unfinished)
                frames = []
                self.warnings.append(f"{paths['mp4'].name} unreadable (a killed run does not finish its movie: "
                                     f"{type(exc).__name__}); it holds only the continued frames")
            for frame in frames:
                self._write_mp4(frame)
            old.unlink()
        self.count = n

    def _write_mp4(self, frame: np.ndarray) -> None:
        frame = pad_even(frame)
        if self._mp4 is None:
            self._mp4 = H264Writer(self.paths["mp4"], self.fps, frame.shape)
        self._mp4.write_frame(frame)

    @property
    def paths(self) -> dict[str, Path]:
        return {"mp4": self.dir / f"{self.stem}.mp4", "gif": self.dir / f"{self.stem}.gif", "png": self.dir / self.frames_dir}

    def append(self, frame: np.ndarray) -> None:
        import imageio.v3 as iio

        if "png" in self.formats:
            iio.imwrite(self.paths["png"] / f"frame_{self.count:05d}.png", frame)
        if "mp4" in self.formats:
            self._write_mp4(frame)
        if "gif" in self.formats:
            self._gif.append(frame)
        self.count += 1

    def close(self) -> None:
        if self._mp4 is not None:
            self._mp4.close()
            self._mp4 = None
        if self._gif:
            write_gif(self.paths["gif"], self._gif, self.fps)
            self._gif = []
