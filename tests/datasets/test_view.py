"""`lerobot-ghcbc-view` writes the animation and the PNG strip of an episode."""

import imageio.v3 as iio
import pytest

from lerobot_ghcbc.datasets import view


@pytest.mark.slow
def test_view_writes_gif_and_strip(record_dataset, tmp_path, capsys):
    root, repo_id = record_dataset("push_button")
    argv = ["--repo-id", repo_id, "--root", str(root), "--episode", "1", "--output-dir", str(tmp_path)]
    assert view.main(argv) == 0
    gif = iio.imread(tmp_path / "episode_1.gif")
    assert gif.ndim == 4 and gif.shape[1:3] == (120, 160) and len(gif) > 10
    strip = iio.imread(tmp_path / "episode_1.png")
    assert strip.shape[0] > 300 and strip.shape[1] > 800
    assert view.main([*argv[:6], "--episode", "7"]) == 2
    assert "out of range" in capsys.readouterr().err
