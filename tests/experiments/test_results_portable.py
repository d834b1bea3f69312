"""Nothing committed under results/ names a machine's directories: every path is repo-relative, and
`collect` keeps it so when it copies lerobot-eval's eval_info.json files (which list their videos by
absolute path) and the blind floor's records."""

from __future__ import annotations

import json
from pathlib import Path

from experiments.reproduce import collect
from experiments.reproduce.results import ABSOLUTE_PATH, repo_relative, repo_relative_text

REPO = Path(__file__).resolve().parents[2]
BINARY = {".png", ".mp4", ".gif", ".jpg", ".jpeg", ".webp", ".pt", ".safetensors"}


def _absolute_paths(text: str) -> list[str]:
    found = [m.group(0) for m in ABSOLUTE_PATH.finditer(text)]
    return found + ([str(REPO)] if str(REPO) in text else [])


def test_no_file_under_results_holds_an_absolute_path() -> None:
    offenders = {}
    for path in sorted((REPO / "results").rglob("*")):
        if not path.is_file() or path.suffix.lower() in BINARY:
            continue
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        if found := _absolute_paths(text):
            offenders[str(path.relative_to(REPO))] = sorted(set(found))[:3]
    assert not offenders, f"absolute paths under results/ (make them repo-relative): {offenders}"


def test_the_pattern_catches_machine_paths_and_not_relative_ones() -> None:
    assert _absolute_paths('"video_paths": ["/work/main/outputs/a.mp4"]')
    assert _absolute_paths("see /home/me/x and /tmp/y")
    assert not _absolute_paths('"outputs/reproduce/sort/act/eval/a.mp4", "data/sort_ee_pose"')
    assert not _absolute_paths("RuntimeError: /__w/torchcodec/src/x.cpp:1397")


def test_repo_relative_rewrites_paths_under_the_root_only(tmp_path: Path) -> None:
    root = tmp_path / "repo"
    data = {"a": f"{root}/outputs/x.mp4", "b": [str(root), f"{root}2/y", 0.1234567], "n": 3}
    assert repo_relative(data, root) == {"a": "outputs/x.mp4", "b": [".", f"{root}2/y", 0.1234567], "n": 3}
    text = json.dumps(data, indent=2)
    assert json.loads(repo_relative_text(text, root)) == repo_relative(data, root)


def test_collect_copies_eval_info_with_repo_relative_paths(tmp_path: Path) -> None:
    src = tmp_path / "eval_info.json"
    info = {
        "overall": {
            "pc_success": 15.0,
            "video_paths": [f"{collect.REPO}/outputs/reproduce/v/eval_episode_0.mp4"],
        }
    }
    src.write_text(json.dumps(info, indent=2))
    dst = tmp_path / "results" / "eval" / "sort" / "ghcbc" / "001500.json"
    collect.copy_portable(src, dst)
    out = json.loads(dst.read_text())
    assert out["overall"] == {"pc_success": 15.0, "video_paths": ["outputs/reproduce/v/eval_episode_0.mp4"]}
    video = tmp_path / "a.mp4"
    video.write_bytes(b"\x00" + str(collect.REPO).encode())  # binary files are copied byte for byte
    collect.copy_portable(video, tmp_path / "b.mp4")
    assert (tmp_path / "b.mp4").read_bytes() == video.read_bytes()


def test_collect_reads_the_blind_floor_dataset_repo_relative(tmp_path: Path) -> None:
    path = tmp_path / "blind_floor.json"
    record = {"n_episodes": 10, "successes": [True] + [False] * 9, "seed": 200000}
    path.write_text(json.dumps({"sort": {**record, "dataset": f"{collect.REPO}/data/sort_ee_pose"}}))
    assert collect.read_blind_floor(path)["sort"]["dataset"] == "data/sort_ee_pose"
    collect.make_portable(path)
    assert json.loads(path.read_text())["sort"]["dataset"] == "data/sort_ee_pose"
