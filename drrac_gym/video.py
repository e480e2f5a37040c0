"""Videos of the envs: MP4 (H.264 through imageio-ffmpeg) or GIF (Pillow) files of rendered
frames, and side-by-side comparisons of controllers on the paper's scenarios.

``drrac-gym reproduce --video`` records every reproduced scenario under DARAC and DRRAC side by
side; ``drrac-gym evaluate --video N`` records the first N episodes of each controller × policy
cell; ``python -m drrac_gym.video SCENARIO OUT`` records one scenario (``make gif`` writes the
README's GIF this way). Needs the ``video`` extra: ``pip install 'drrac-gym[video]'``.

Frames come from ``render_mode="rgb_array"`` envs, which are always closed when a recording ends
(an OSMesa renderer left to Python's exit raises a ctypes error).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Callable, Sequence
from itertools import zip_longest
from typing import Any

import gymnasium as gym
import numpy as np

from drrac_gym import scenarios
from drrac_gym import validation as check
from drrac_gym.errors import DrracGymError, InvalidArgumentError
from drrac_gym.scenarios import Scenario, scenario_steps

#: The laws the paper compares: the panels of a scenario video, left to right, and the controllers
#: of every reproduced scenario.
COMPARED = ("darac", "drrac")
#: Playback speed (× real time) of scenario videos per env id, default 1. The two-link DARAC arm
#: fluctuates at about 12 Hz at the boundary: a quarter speed shows it at 3 Hz, sampled at 100 Hz.
PLAYBACK_SPEED = {"drrac_gym/TwoLink-v0": 0.25}
#: Camera of scenario videos: both envs name "upper" the part of their workspace where the
#: paper's runs happen.
SCENARIO_CAMERA = "upper"
#: Scenarios shorter than this (s of simulated time) get no video from ``reproduce --video``:
#: nothing moves visibly (e.g. the 45 ms one-sample removal run).
MIN_DURATION = 0.5
VIDEO_SUFFIXES = (".mp4", ".gif")
#: Palette size of GIFs (at most 256).
GIF_COLOURS = 128
_EXTRA_HINT = "video output needs the 'video' extra: pip install 'drrac-gym[video]'"


def check_available(suffix: str = ".mp4") -> None:
    """Raise ``ImportError`` (saying how to install them) if the packages that write ``suffix``
    files are missing: Pillow for GIF, imageio and imageio-ffmpeg for MP4."""
    try:
        import PIL.Image  # noqa: F401  (the 'video' extra)

        if suffix != ".gif":
            import imageio.v2  # noqa: F401  (the 'video' extra)
            import imageio_ffmpeg  # noqa: F401
    except ImportError as err:
        raise ImportError(f"{_EXTRA_HINT} ({err})") from err


class VideoWriter(contextlib.AbstractContextManager["VideoWriter"]):
    """Writes RGB frames ``(h, w, 3)`` uint8, all of one size, to ``path``: an H.264 MP4
    (yuv420p, streamed to ffmpeg) or, for a ``.gif`` path, an animated GIF with one palette
    (frames held in memory and written by :meth:`close`; keep GIFs short). MP4 frames of odd size are padded by one pixel,
    since yuv420p needs even sizes. Use as a context manager; ``frames`` counts the frames."""

    def __init__(self, path: str, fps: float) -> None:
        suffix = os.path.splitext(path)[1].lower()
        if suffix not in VIDEO_SUFFIXES:
            raise InvalidArgumentError(
                f"video path must end in {' or '.join(VIDEO_SUFFIXES)}, got {path!r}"
            )
        self.path, self.fps, self.frames = path, check.positive("fps", fps), 0
        self._gif: list[Any] | None = [] if suffix == ".gif" else None
        self._mp4 = None
        check_available(suffix)
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        if self._gif is None:
            import imageio.v2 as imageio  # the 'video' extra

            self._mp4 = imageio.get_writer(path, fps=self.fps, codec="libx264", quality=7,
                                           pixelformat="yuv420p", macro_block_size=1,
                                           ffmpeg_log_level="error")

    def append(self, frame: np.ndarray) -> None:
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise InvalidArgumentError(
                f"frame must be (h, w, 3) uint8, got {frame.shape} {frame.dtype}"
            )
        if self._gif is not None:
            self._gif.append(frame.copy())
        else:
            h, w = frame.shape[:2]
            self._mp4.append_data(np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge"))
        self.frames += 1

    def close(self) -> None:
        if self._mp4 is not None:
            self._mp4.close()
            self._mp4 = None
        if self._gif:
            from PIL import Image  # the 'video' extra

            # One palette for the whole GIF, from up to 16 frames spread over it: no flicker
            # between frames, and a smaller file.
            sample = self._gif[:: max(1, len(self._gif) // 16)]
            palette = Image.fromarray(np.concatenate(sample)).quantize(GIF_COLOURS)
            first, *rest = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE)
                            for f in self._gif]
            first.save(self.path, save_all=True, append_images=rest, loop=0, optimize=True,
                       duration=round(1000.0 / self.fps))
            self._gif = []

    def __exit__(self, *exc: object) -> None:
        self.close()


def annotate(frame: np.ndarray, text: str) -> np.ndarray:
    """``frame`` with ``text`` in its top-left corner, white on a dark box."""
    from PIL import Image, ImageDraw, ImageFont  # the 'video' extra

    image = Image.fromarray(frame)
    size = max(10, frame.shape[0] // 22)
    try:
        font = ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: the fixed bitmap font
        font = ImageFont.load_default()
    draw = ImageDraw.Draw(image)
    *_, right, bottom = draw.textbbox((6, 4), text, font=font)
    draw.rectangle((0, 0, right + 6, bottom + 4), fill=(30, 30, 35))
    draw.text((6, 4), text, font=font, fill=(255, 255, 255))
    return np.asarray(image)


def labelled_frame(env: Any, label: str) -> np.ndarray:
    """``env.render()`` with ``label`` and the simulated time in its corner."""
    return annotate(env.render(), f"{label}  t = {env.unwrapped.data.time:.2f} s")


def frame_recorder(writer: VideoWriter, env: Any, label: str) -> Callable[[], None]:
    """A callback that appends ``env``'s current frame, labelled, to ``writer``."""
    return lambda: writer.append(labelled_frame(env, label))


def side_by_side(frames: Sequence[np.ndarray], gap: int = 4) -> np.ndarray:
    """Frames of equal height joined left to right with a white ``gap`` (pixels)."""
    h = frames[0].shape[0]
    spacer = np.full((h, gap, 3), 255, np.uint8)
    parts = [frames[0]]
    for frame in frames[1:]:
        parts += [spacer, frame]
    return np.concatenate(parts, axis=1)


def frame_ticks(scenario: Scenario, fps: float, speed: float) -> tuple[int, float]:
    """Control ticks per video frame for ``speed`` × real time at about ``fps``, and the exact
    fps that keeps the speed (frames are whole env steps)."""
    probe = gym.make(scenario.env_id, **scenario.env_kwargs)
    period = probe.unwrapped.control_period
    probe.close()
    ticks = max(1, round(speed / (fps * period)))
    return ticks, speed / (ticks * period)


def record_scenario(
    scenario: Scenario, path: str, controllers: Sequence[str] = COMPARED,
    duration: float | None = None, *, width: int = 360, height: int = 360, fps: float = 25.0,
    speed: float | None = None, camera: str | int = SCENARIO_CAMERA,
) -> int:
    """Record ``scenario`` under each of ``controllers``, side by side and labelled, to ``path``
    (``.mp4`` or ``.gif``), for ``duration`` s of simulated time (default: the scenario's),
    through ``camera``.

    Playback is ``speed`` × real time (default :data:`PLAYBACK_SPEED`, else 1) at about ``fps``:
    each frame is one env step of ``ticks_per_step`` control ticks (:func:`frame_ticks`). With a
    fixed target the trajectory does not depend on how ticks are grouped into steps, so it is the
    run of :func:`~drrac_gym.scenarios.run_scenario`. A run that ends early (numerical failure)
    holds its last frame. Returns the number of frames written."""
    if speed is None:
        speed = PLAYBACK_SPEED.get(scenario.env_id, 1.0)
    speed = check.positive("speed", speed)
    if duration is not None:
        duration = check.positive("duration", duration)
    ticks, fps = frame_ticks(scenario, check.positive("fps", fps), speed)
    render = {"render_mode": "rgb_array", "width": width, "height": height,
              "ticks_per_step": ticks, "camera": camera}
    with contextlib.ExitStack() as stack:
        streams = [stack.enter_context(contextlib.closing(
            scenario_steps(scenario, c, duration, **render))) for c in controllers]
        writer = stack.enter_context(VideoWriter(path, fps))
        last: list[np.ndarray | None] = [None] * len(streams)
        for items in zip_longest(*streams):
            for k, item in enumerate(items):
                if item is not None:
                    env, info = item
                    failed = " (numerical failure)" if info.get("numerical_failure") else ""
                    last[k] = labelled_frame(env, controllers[k].upper() + failed)
            writer.append(side_by_side(last))
        return writer.frames


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m drrac_gym.video SCENARIO OUT``: one scenario, DARAC and DRRAC side by side.
    A bad value is one line on stderr and exit code 2."""
    known = {s.name: s for s in (scenarios.TWO_LINK_OUTSIDE, scenarios.TWO_LINK_SINGULAR,
                                 *scenarios.PUMA_SCENARIOS)}
    parser = argparse.ArgumentParser(prog="python -m drrac_gym.video", description=main.__doc__)
    parser.add_argument("scenario", choices=sorted(known))
    parser.add_argument("out", help="output file, .mp4 or .gif")
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds")
    parser.add_argument("--size", type=int, default=360, help="pixels per panel (square)")
    parser.add_argument("--fps", type=float, default=25.0, help="frames per second (about)")
    parser.add_argument("--speed", type=float, default=None, help="playback speed × real time")
    parser.add_argument("--controllers", nargs="+", default=list(COMPARED), metavar="NAME")
    parser.add_argument("--camera", default=SCENARIO_CAMERA, help="camera of the env")
    args = parser.parse_args(argv)
    try:
        frames = record_scenario(known[args.scenario], args.out, args.controllers, args.duration,
                                 width=args.size, height=args.size, fps=args.fps,
                                 speed=args.speed, camera=args.camera)
    except (DrracGymError, ImportError) as err:  # bad input, or the 'video' extra missing
        parser.exit(2, f"{parser.prog}: error: {err}\n")
    print(f"wrote {args.out}: {frames} frames, {os.path.getsize(args.out) / 1e3:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
