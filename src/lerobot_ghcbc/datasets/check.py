"""Is a LeRobotDataset's directory whole and consistent? One cheap pass before anything reads it.

``lerobot-train --policy.type=ghcbc`` (while its command line is parsed), ``lerobot-ghcbc-annotate``
(before it writes anything) and ``lerobot-ghcbc-view`` call :func:`check_dataset`. A bad dataset
is refused with one line naming the file or the key and the fix, instead of a traceback from
deep inside LeRobot's loader (or a NaN loss hours later). Nothing is written or repaired.

What it reads, with the libraries' own readers and no decoding of the data beyond two frames per
video file:

- ``meta/info.json`` (``json``): present, valid, LeRobot v3.0 (a v2.1 dataset gets LeRobot's
  conversion command), with ``fps``, ``features``, ``total_episodes``, ``total_frames``;
- ``meta/episodes/*/*.parquet`` (pyarrow): one row per episode, as many as ``total_episodes``,
  lengths summing to ``total_frames``;
- every data file an episode names (``pyarrow.parquet`` footer: present, not cut short, the row
  count the episodes claim, a column of the declared width for every feature), then its
  ``timestamp`` column (steps of ``1 / fps``) and its float feature columns (``numpy.isfinite``);
- every video file an episode names (PyAV): present, opens, the declared frame size and ``fps``,
  long enough for its last episode, and its last frames decode (a file cut short fails there).

Measured on the 50-episode push_button recording (2026 frames, one data and one video file): see
``docs/errors.md``.
"""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lerobot_ghcbc.errors import UsageError

INFO_FILE = "meta/info.json"
EPISODES_DIR = "meta/episodes"
V21_EPISODES_FILE = "meta/episodes.jsonl"  # LeRobot v2.1's episode list; v3.0 keeps parquet files
RESTORE = "restore it from where the dataset came from (a copy, or the Hub)"
# LeRobot's bookkeeping columns: checked for presence, not for finiteness.
BOOKKEEPING = ("timestamp", "frame_index", "episode_index", "index", "task_index")
TIMESTAMP_TOLERANCE_S = 1e-4  # LeRobot's default tolerance_s


class DatasetError(UsageError):
    """A dataset's files are missing, cut short or disagree with ``meta/info.json``; the message
    names the file or key and the fix."""


@dataclass
class DatasetSummary:
    """What the check read, for the callers' own rules (episode lengths against a chunk)."""

    root: Path
    fps: float
    features: dict[str, Any]
    episode_lengths: dict[int, int] = field(default_factory=dict)
    episode_files: dict[int, str] = field(default_factory=dict)  # episode -> its data file

    def shortest_episode(self) -> tuple[int, int]:
        """(episode index, length) of the shortest episode."""
        episode = min(self.episode_lengths, key=lambda ep: (self.episode_lengths[ep], ep))
        return episode, self.episode_lengths[episode]


def is_dataset_dir(root: str | Path) -> bool:
    return (Path(root) / INFO_FILE).is_file()


def check_dataset(
    root: str | Path,
    repo_id: str | None = None,
    flag: str = "--root",
    check_finite: bool = True,
) -> DatasetSummary:
    """Raise :class:`DatasetError` unless the LeRobotDataset at ``root`` is whole; ``flag`` is how
    the command line named ``root`` (``--root``, ``--dataset.root``), ``repo_id`` goes into the
    conversion command of a v2.1 dataset. ``check_finite``: also refuse NaN / inf in the float
    features (a viewer may want to look at them)."""
    root = Path(root)
    where = f"{flag} {root}"
    info = _read_info(root, where)
    _check_version(root, info, where, repo_id)
    features = info["features"]
    fps = info["fps"]
    episodes = _read_episodes(root, where)
    _check_totals(info, episodes, where)
    summary = DatasetSummary(root, fps, features)
    by_file: dict[str, list[dict]] = defaultdict(list)
    for ep in episodes:
        path = _format_path(
            info, "data_path", where, chunk_index=ep["data/chunk_index"], file_index=ep["data/file_index"]
        )
        by_file[path].append(ep)
        summary.episode_lengths[ep["episode_index"]] = ep["length"]
        summary.episode_files[ep["episode_index"]] = path
    for path, eps in by_file.items():
        _check_data_file(root, path, eps, features, fps, where, check_finite, repo_id)
    for key, feature in features.items():
        if feature.get("dtype") == "video":
            _check_videos(root, info, key, feature, episodes, fps, where)
    return summary


# -- meta/ -----------------------------------------------------------------------------------


def _read_info(root: Path, where: str) -> dict[str, Any]:
    path = root / INFO_FILE
    if not path.is_file():
        if (root / V21_EPISODES_FILE).is_file():
            raise DatasetError(f"{where} has {V21_EPISODES_FILE} but no {INFO_FILE}; {RESTORE}")
        raise DatasetError(f"{where} is not a LeRobotDataset (no {INFO_FILE}); expected a dataset directory")
    try:
        info = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise DatasetError(f"{where}: {INFO_FILE} is not readable JSON ({error}); {RESTORE}") from None
    if not isinstance(info, dict):
        raise DatasetError(f"{where}: {INFO_FILE} is not a JSON object; {RESTORE}")
    for key, kind in (("codebase_version", str), ("fps", (int, float)), ("features", dict)):
        if not isinstance(info.get(key), kind) or (key == "fps" and info[key] <= 0):
            raise DatasetError(
                f"{where}: {INFO_FILE} has no valid {key!r} (found {info.get(key)!r}); {RESTORE}"
            )
    return info


def _check_version(root: Path, info: dict, where: str, repo_id: str | None) -> None:
    from lerobot.datasets.dataset_metadata import CODEBASE_VERSION
    from packaging.version import InvalidVersion, Version

    found = info["codebase_version"]
    try:
        major = Version(found).major
    except InvalidVersion:
        raise DatasetError(
            f"{where}: {INFO_FILE} codebase_version {found!r} is not a version; expected {CODEBASE_VERSION!r}"
        ) from None
    current = Version(CODEBASE_VERSION).major
    if major < current or (root / V21_EPISODES_FILE).is_file():
        repo = repo_id or f"local/{root.name}"
        raise DatasetError(
            f"{where} is a LeRobot {found} dataset ({INFO_FILE} codebase_version {found!r}, "
            f"{V21_EPISODES_FILE}); LeRobot 0.6 reads {CODEBASE_VERSION}: convert it with "
            f"python -m lerobot.scripts.convert_dataset_v21_to_v30 --repo-id={repo} --root={root} "
            f"--push-to-hub=false (it keeps the original as {root}_old)"
        )
    if major > current:
        raise DatasetError(
            f"{where}: {INFO_FILE} codebase_version {found!r} is newer than this LeRobot's "
            f"{CODEBASE_VERSION!r}; upgrade lerobot"
        )
    for key in ("total_episodes", "total_frames"):
        if not isinstance(info.get(key), int):
            raise DatasetError(
                f"{where}: {INFO_FILE} has no valid {key!r} (found {info.get(key)!r}); {RESTORE}"
            )


def _read_episodes(root: Path, where: str) -> list[dict]:
    import pyarrow as pa
    import pyarrow.parquet as pq

    files = sorted((root / EPISODES_DIR).glob("*/*.parquet"))
    if not files:
        raise DatasetError(
            f"{where}: {EPISODES_DIR}/ holds no episode file (chunk-*/file-*.parquet); {RESTORE}"
        )
    wanted = ("episode_index", "length", "data/chunk_index", "data/file_index")
    episodes: list[dict] = []
    for path in files:
        rel = path.relative_to(root).as_posix()
        try:
            schema = pq.read_schema(path)
            video_columns = [n for n in schema.names if n.startswith("videos/")]
            missing = [n for n in wanted if n not in schema.names]
            if missing:
                raise DatasetError(f"{where}: {rel} has no column {missing[0]!r}; {RESTORE}")
            table = pq.read_table(path, columns=[*wanted, *video_columns])
        except (OSError, pa.ArrowException) as error:
            raise DatasetError(
                f"{where}: {rel} is not a readable parquet file ({_short(error)}); {RESTORE}"
            ) from None
        episodes.extend(table.to_pylist())
    episodes.sort(key=lambda ep: ep["episode_index"])
    return episodes


def _check_totals(info: dict, episodes: list[dict], where: str) -> None:
    indices = [ep["episode_index"] for ep in episodes]
    if info["total_episodes"] != len(episodes):
        raise DatasetError(
            f"{where}: {INFO_FILE} total_episodes={info['total_episodes']} but {EPISODES_DIR}/ lists "
            f'{len(episodes)} episodes; set "total_episodes": {len(episodes)} in {INFO_FILE} if they are '
            f"all there, else {RESTORE}"
        )
    if indices != list(range(len(episodes))):
        raise DatasetError(
            f"{where}: {EPISODES_DIR}/ lists episodes {_span(indices)}, expected 0..{len(episodes) - 1} once each; {RESTORE}"
        )
    frames = sum(ep["length"] for ep in episodes)
    if info["total_frames"] != frames:
        raise DatasetError(
            f"{where}: {INFO_FILE} total_frames={info['total_frames']} but the episodes in {EPISODES_DIR}/ hold "
            f'{frames} frames; set "total_frames": {frames} in {INFO_FILE} if they are all there, else {RESTORE}'
        )


def _format_path(info: dict, template_key: str, where: str, **values: Any) -> str:
    template = info.get(template_key)
    try:
        return template.format(**values)
    except (AttributeError, KeyError, IndexError, ValueError):
        raise DatasetError(
            f"{where}: {INFO_FILE} has no valid {template_key!r} (found {template!r}); {RESTORE}"
        ) from None


# -- data/ -----------------------------------------------------------------------------------


def _check_data_file(
    root: Path,
    rel: str,
    episodes: list[dict],
    features: dict,
    fps: float,
    where: str,
    check_finite: bool,
    repo_id: str | None,
) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = root / rel
    names = _span([ep["episode_index"] for ep in episodes])
    if not path.is_file():
        raise DatasetError(f"{where}: {rel} is missing (it holds episode {names}); {RESTORE}")
    try:
        parquet = pq.ParquetFile(path)
    except (OSError, pa.ArrowException) as error:
        raise DatasetError(
            f"{where}: {rel} is not a readable parquet file, cut short or damaged ({_short(error)}); {RESTORE}"
        ) from None
    expected = sum(ep["length"] for ep in episodes)
    if parquet.metadata.num_rows != expected:
        raise DatasetError(
            f"{where}: {rel} holds {parquet.metadata.num_rows} frames but {EPISODES_DIR}/ puts {expected} "
            f"there (episode {names}); {RESTORE}"
        )
    schema = parquet.schema_arrow
    floats = []
    for key, feature in features.items():
        if feature.get("dtype") == "video":
            continue
        if key not in schema.names:
            raise DatasetError(
                f"{where}: {INFO_FILE} declares the feature {key!r} but {rel} has no such column; remove it "
                f'from "features" in {INFO_FILE} if the dataset never had it, else {RESTORE}'
            )
        shape = list(feature.get("shape") or [])
        width = _stored_width(schema.field(key).type)
        if len(shape) == 1 and width is not None and width != shape[0]:
            raise DatasetError(
                f"{where}: {INFO_FILE} features[{key!r}] has shape {shape} but {rel} stores {width} values "
                f'per frame; set its "shape": [{width}] in {INFO_FILE}'
            )
        if feature.get("dtype") in ("float32", "float64") and key not in BOOKKEEPING:
            floats.append(key)
    try:
        table = parquet.read(
            columns=["episode_index", "frame_index", "timestamp", *(floats if check_finite else [])]
        )
    except (OSError, pa.ArrowException, KeyError) as error:
        raise DatasetError(f"{where}: {rel} cannot be read ({_short(error)}); {RESTORE}") from None
    episode = table.column("episode_index").to_numpy()
    _check_timestamps(table.column("timestamp").to_numpy(), episode, fps, rel, where)
    for key in floats if check_finite else []:
        values = _as_matrix(table.column(key))
        bad = ~np.isfinite(values).all(axis=1)
        if bad.any():
            first = int(np.argmax(bad))
            frames = table.column("frame_index").to_numpy()
            kind = "NaN" if np.isnan(values[first]).any() else "inf"
            bad_episodes = sorted({int(e) for e in episode[bad]})
            repo = repo_id or f"local/{root.name}"
            raise DatasetError(
                f"{where}: {rel} has {kind} in {key!r} at episode {int(episode[first])}, frame "
                f"{int(frames[first])} ({int(bad.sum())} frame(s) of episode {_span(bad_episodes)}); fix the "
                f"recording, or drop the episodes with lerobot-edit-dataset --repo_id {repo} --root {root} "
                f"--new_repo_id {repo}_clean --new_root {root}_clean --operation.type delete_episodes "
                f'--operation.episode_indices "{bad_episodes}"'
            )


def _check_timestamps(timestamps: np.ndarray, episode: np.ndarray, fps: float, rel: str, where: str) -> None:
    same = episode[1:] == episode[:-1]
    steps = np.diff(timestamps.astype(np.float64))[same]
    if not len(steps):
        return
    off = np.abs(steps - 1 / fps) > TIMESTAMP_TOLERANCE_S
    if off.any():
        step = float(np.median(steps))
        found = f"{round(1 / step, 3):g} fps" if step > 0 else "not increasing"
        raise DatasetError(
            f"{where}: {INFO_FILE} fps={fps} but the timestamps in {rel} advance {step:.4g} s per frame "
            f'({found}); set "fps" in {INFO_FILE} to the rate the dataset was recorded at'
            + (f" ({round(1 / step):d})" if step > 0 else "")
        )


def _stored_width(arrow_type: Any) -> int | None:
    """Values per frame of a parquet column: 1 for a scalar, n for a fixed-size list, else None."""
    import pyarrow as pa

    if pa.types.is_fixed_size_list(arrow_type):
        return arrow_type.list_size
    if pa.types.is_floating(arrow_type) or pa.types.is_integer(arrow_type) or pa.types.is_boolean(arrow_type):
        return 1
    return None


def _as_matrix(column: Any) -> np.ndarray:
    import pyarrow as pa

    column = column.combine_chunks() if isinstance(column, pa.ChunkedArray) else column
    if pa.types.is_fixed_size_list(column.type):
        return column.flatten().to_numpy(zero_copy_only=False).reshape(len(column), column.type.list_size)
    if pa.types.is_list(column.type) or pa.types.is_large_list(column.type):
        return np.stack([np.asarray(v, dtype=np.float64) for v in column.to_pylist()])
    return column.to_numpy(zero_copy_only=False).reshape(len(column), 1)


# -- videos/ ---------------------------------------------------------------------------------


def _check_videos(
    root: Path, info: dict, key: str, feature: dict, episodes: list[dict], fps: float, where: str
) -> None:
    by_file: dict[str, list[dict]] = defaultdict(list)
    for ep in episodes:
        try:
            chunk, file = ep[f"videos/{key}/chunk_index"], ep[f"videos/{key}/file_index"]
        except KeyError:
            raise DatasetError(
                f"{where}: {INFO_FILE} declares the video {key!r} but {EPISODES_DIR}/ has no videos/{key}/ "
                f'columns; remove it from "features" in {INFO_FILE} if the dataset never had it, else {RESTORE}'
            ) from None
        by_file[
            _format_path(info, "video_path", where, video_key=key, chunk_index=chunk, file_index=file)
        ].append(ep)
    for rel, eps in by_file.items():
        _check_video_file(root, rel, key, feature, eps, fps, where)


def _check_video_file(
    root: Path, rel: str, key: str, feature: dict, episodes: list[dict], fps: float, where: str
) -> None:
    import av

    path = root / rel
    names = _span([ep["episode_index"] for ep in episodes])
    if not path.is_file():
        raise DatasetError(f"{where}: {rel} is missing (it holds {key!r} of episode {names}); {RESTORE}")
    end = max(ep[f"videos/{key}/to_timestamp"] for ep in episodes)
    try:
        with av.open(str(path)) as container:
            if not container.streams.video:
                raise DatasetError(f"{where}: {rel} holds no video stream; {RESTORE}")
            stream = container.streams.video[0]
            shape = list(feature.get("shape") or [])
            size = {"height": stream.codec_context.height, "width": stream.codec_context.width}
            names_hw = list(feature.get("names") or ["height", "width", "channels"])
            if len(shape) == len(names_hw) and {"height", "width"} <= set(names_hw):
                fixed = [size.get(name, dim) for name, dim in zip(names_hw, shape, strict=True)]
                if fixed != shape:
                    raise DatasetError(
                        f"{where}: {rel} is {size['width']}x{size['height']} pixels but {INFO_FILE} "
                        f'features[{key!r}] has shape {shape}; set its "shape": {fixed} in {INFO_FILE}'
                    )
            rate = float(stream.average_rate) if stream.average_rate else None
            if rate is not None and abs(rate - fps) > 1e-3 * fps:
                raise DatasetError(
                    f'{where}: {rel} plays at {rate:g} fps but {INFO_FILE} fps={fps}; set "fps": {rate:g} in '
                    f"{INFO_FILE} if the recording ran at that rate, else {RESTORE}"
                )
            duration = float(stream.duration * stream.time_base) if stream.duration else None
            if duration is not None and duration + 0.5 / fps < end:
                raise DatasetError(
                    f"{where}: {rel} holds {duration:.3f} s of video but {EPISODES_DIR}/ has episode {names} "
                    f"end at {end:.3f} s; {RESTORE}"
                )
            # The tail: seek to the last keyframe and decode to the end. A file cut short (its index
            # at the front, as LeRobot writes mp4) opens, but its last frames are gone or broken.
            last = end - 1 / fps
            container.seek(int(last / stream.time_base), stream=stream, backward=True)
            decoded = [frame.time for frame in container.decode(stream) if frame.time is not None]
    except DatasetError:
        raise
    except (av.FFmpegError, EOFError, OSError, ValueError) as error:
        raise DatasetError(
            f"{where}: {rel} is not a readable video, cut short or damaged ({_short(error)}); {RESTORE}"
        ) from None
    if not decoded or max(decoded) < last - 0.5 / fps:
        reached = f"{max(decoded):.3f} s" if decoded else "no frame"
        raise DatasetError(
            f"{where}: {rel} is cut short: its last frames decode to {reached}, but episode {names} needs "
            f"frames up to {last:.3f} s; {RESTORE}"
        )


# -- messages --------------------------------------------------------------------------------


def _span(indices: list[int]) -> str:
    """``3``, ``0-49`` or ``1, 4, 7`` (at most five listed)."""
    indices = sorted(indices)
    if len(indices) == 1:
        return str(indices[0])
    if indices == list(range(indices[0], indices[-1] + 1)):
        return f"{indices[0]}-{indices[-1]}"
    shown = ", ".join(map(str, indices[:5]))
    return shown + (f" and {len(indices) - 5} more" if len(indices) > 5 else "")


def _short(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return text if len(text) <= 120 else text[:117] + "..."
