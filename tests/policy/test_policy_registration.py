"""After install, LeRobot's own discovery finds the policy (fresh interpreter, as the CLIs do)."""

from __future__ import annotations

import subprocess
import sys
import textwrap


def test_lerobot_discovers_ghcbc_in_a_fresh_process():
    code = textwrap.dedent(
        """
        import sys
        from lerobot.configs import PreTrainedConfig
        from lerobot.utils.import_utils import register_third_party_plugins
        register_third_party_plugins()
        assert "ghcbc" in PreTrainedConfig.get_known_choices(), PreTrainedConfig.get_known_choices()
        from lerobot.policies.factory import get_policy_class, make_pre_post_processors
        policy_class = get_policy_class("ghcbc")
        config = PreTrainedConfig.get_choice_class("ghcbc")()
        pre, post = make_pre_post_processors(config)
        steps = [type(step).__name__ for step in pre.steps]
        assert "ReferencePoseNormalizerStep" in steps, steps
        assert "mujoco" not in sys.modules
        print(policy_class.__name__)
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip().endswith("GHCBCPolicy")
