"""Which LeRobot video decoder to use here, and a one-line notice instead of a traceback.

LeRobot's default decoder is torchcodec, which needs the system FFmpeg libraries (Debian:
``apt-get install ffmpeg``); it decodes a current frame ~3.6x faster than pyav on this project's
datasets. Without the libraries LeRobot falls back to pyav after logging the whole loader error
(~90 lines) in every command; :func:`quiet_torchcodec_fallback` shortens that to one line.

    lerobot-train ... --dataset.video_backend=$(python -m lerobot_ghcbc.datasets.video)
"""

import contextlib
import functools
import importlib
import logging
import sys
from collections.abc import Iterator

FALLBACK_NOTICE = (
    "torchcodec cannot load the system FFmpeg libraries (Debian/Ubuntu: apt-get install ffmpeg); "
    "decoding videos with pyav, which is slower."
)
# LeRobot 0.6's fallback warning in lerobot.utils.import_utils.get_safe_default_video_backend.
_LEROBOT_FALLBACK_MARK = "'torchcodec' is installed but cannot be loaded"


@functools.cache
def torchcodec_works() -> bool:
    """True when torchcodec imports and finds its FFmpeg libraries."""
    try:
        importlib.import_module("torchcodec.decoders")
    except (ImportError, OSError, RuntimeError):
        return False
    return True


def best_video_backend() -> str:
    """ "torchcodec" when it works here, else "pyav"."""
    return "torchcodec" if torchcodec_works() else "pyav"


class _OneLineFallback(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        if _LEROBOT_FALLBACK_MARK in str(record.msg):
            record.msg, record.args = FALLBACK_NOTICE, ()
        return True


def quiet_torchcodec_fallback() -> None:
    """Replace LeRobot's multi-line torchcodec fallback warning by :data:`FALLBACK_NOTICE`."""
    logger = logging.getLogger("lerobot.utils.import_utils")
    if not any(isinstance(f, _OneLineFallback) for f in logger.filters):
        logger.addFilter(_OneLineFallback())


@contextlib.contextmanager
def quiet_libav() -> Iterator[None]:
    """FFmpeg's own messages below warnings hidden while LeRobot writes videos: its mp4 muxer says
    "Starting second pass: moving the moov atom ..." at info level once per saved episode (LeRobot
    concatenates each episode into the chunk's file with faststart), straight into the progress bar."""
    import av.logging

    av.logging.set_libav_level(av.logging.WARNING)
    try:
        yield
    finally:
        # PyAV can set libav's level but not read it back: restore libav's own default.
        av.logging.set_libav_level(av.logging.INFO)


def main() -> None:
    backend = best_video_backend()
    if backend != "torchcodec":
        print(FALLBACK_NOTICE, file=sys.stderr)
    print(backend)


if __name__ == "__main__":
    main()
