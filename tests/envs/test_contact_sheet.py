"""`lerobot-ghcbc-contact-sheet`: a PNG of every task at reset, written whole or not at all."""

import pytest

pytest.importorskip("mujoco")

from lerobot_ghcbc.envs import contact_sheet


@pytest.mark.slow
@pytest.mark.sim
def test_contact_sheet_writes_one_png_and_never_replaces_it_unasked(tmp_path, capsys):
    out = tmp_path / "sheet.png"
    assert contact_sheet.main(["--out", str(out), "--seeds", "0"]) == 0
    first = out.read_bytes()
    assert first.startswith(b"\x89PNG") and [p.name for p in tmp_path.iterdir()] == ["sheet.png"]
    assert contact_sheet.main(["--out", str(out), "--seeds", "1"]) == 2
    assert "--overwrite" in capsys.readouterr().err.strip().splitlines()[-1] and out.read_bytes() == first
    assert contact_sheet.main(["--out", str(out), "--seeds", "1", "--overwrite"]) == 0
    assert out.read_bytes() != first
