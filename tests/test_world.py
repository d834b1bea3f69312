"""The world's facts: one choice checker and message for every layer, layouts, the home keyframe."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from importlib.resources import files

import numpy as np
import pytest

from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.world import (
    ACTION_DIM,
    ACTION_NAMES,
    ACTION_SPACES,
    ARM_JOINTS,
    EE_POSE_DIM,
    EE_POSE_NAMES,
    FINGER_JOINTS,
    GRIPPER_INDEX,
    HOME_KEYFRAME,
    HOME_Q,
    LIGHTINGS,
    MJCF_PACKAGE,
    ROBOT_XML,
    STATE_DIM,
    STATE_NAMES,
    TASKS,
    check_choice,
    keyframe_qpos,
)


def test_check_choice_returns_the_value_or_names_every_choice() -> None:
    assert check_choice("--task", "sort", TASKS) == "sort"
    with pytest.raises(ValueError) as error:
        check_choice("--task", "stack", TASKS)
    assert str(error.value) == "--task 'stack' is unknown; choose one of sort, push_button, basketball"
    with pytest.raises(ValueError, match="choose one of rgb_array, None"):
        check_choice("render_mode", "human", ("rgb_array", None))


def _expected(arg_name: str, value: str, allowed: tuple) -> str:
    with pytest.raises(ValueError) as error:
        check_choice(arg_name, value, allowed)
    return str(error.value)


def _make_expert(value):
    from lerobot_ghcbc.experts import make_expert

    make_expert(value)


def _env_config(field):
    def build(value):
        from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig

        SawyerEnvConfig(**{field: value})

    return build


def _features(value):
    from lerobot_ghcbc.datasets.features import sawyer_features

    sawyer_features(value)


def _record_config(field):
    def build(value):
        from lerobot_ghcbc.datasets.record import RecordConfig

        RecordConfig(**{"task": "sort", "root": "unused", field: value})

    return build


def _sawyer_env(field):
    def build(value):
        pytest.importorskip("mujoco")
        from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

        SawyerEnv(**{field: value})

    return build


@pytest.mark.parametrize(
    ("build", "arg_name", "value", "allowed"),
    [
        (_make_expert, "task", "stack", TASKS),
        (_env_config("task"), "env.task", "stack", TASKS),
        (_env_config("action_space"), "env.action_space", "cartesian", ACTION_SPACES),
        (_env_config("lighting"), "env.lighting", "dark", LIGHTINGS),
        (_features, "action_space", "cartesian", ACTION_SPACES),
        (_record_config("task"), "--task", "stack", TASKS),
        (_record_config("action_space"), "--action-space", "cartesian", ACTION_SPACES),
        (_sawyer_env("task"), "task", "stack", TASKS),
        (_sawyer_env("action_space"), "action_space", "cartesian", ACTION_SPACES),
        (_sawyer_env("lighting"), "lighting", "dark", LIGHTINGS),
    ],
    ids=lambda p: p if isinstance(p, str) else None,
)
def test_every_layer_rejects_a_bad_choice_in_the_one_format(build, arg_name, value, allowed) -> None:
    # The env config raises GHCBCConfigError (spelling the field as --env.<field>), not ValueError:
    # draccus would hide a ValueError from lerobot-eval (see lerobot_ghcbc.errors).
    with pytest.raises((ValueError, GHCBCConfigError), match=re.escape(_expected(arg_name, value, allowed))):
        build(value)


def test_vector_layouts_agree() -> None:
    assert len(STATE_NAMES) == STATE_DIM == len(EE_POSE_NAMES) == EE_POSE_DIM == ACTION_DIM == 8
    assert set(ACTION_NAMES) == set(ACTION_SPACES)
    assert STATE_NAMES[GRIPPER_INDEX] == EE_POSE_NAMES[GRIPPER_INDEX] == "gripper"
    for names in ACTION_NAMES.values():
        assert len(names) == ACTION_DIM and names[GRIPPER_INDEX] == "gripper_cmd"
    assert ACTION_NAMES["joint"][:7] == ARM_JOINTS == STATE_NAMES[:7]


def test_joint_names_are_the_mjcf_joints_in_qpos_order() -> None:
    root = ET.fromstring((files(MJCF_PACKAGE) / ROBOT_XML).read_text())
    joints = [j.get("name") for j in root.iter("joint") if j.get("name")]
    assert tuple(joints) == (*ARM_JOINTS, *FINGER_JOINTS)


def test_home_pose_is_the_mjcf_keyframe_at_the_papers_posture() -> None:
    # The paper's initial posture, to the 7 digits the keyframe is written with.
    np.testing.assert_allclose(HOME_Q, np.deg2rad([0.0, -60.0, 0.0, 60.0, 0.0, 90.0, 0.0]), atol=1e-7)
    assert not HOME_Q.flags.writeable
    qpos = keyframe_qpos(HOME_KEYFRAME)
    np.testing.assert_array_equal(qpos[len(ARM_JOINTS) :], 0.0)  # gripper open
    with pytest.raises(ValueError, match="'away' not found"):
        keyframe_qpos("away")


def test_home_pose_matches_the_keyframe_mujoco_loads() -> None:
    mujoco = pytest.importorskip("mujoco")
    model = mujoco.MjModel.from_xml_path(str(files(MJCF_PACKAGE) / ROBOT_XML))
    np.testing.assert_array_equal(model.key(HOME_KEYFRAME).qpos[: len(ARM_JOINTS)], HOME_Q)
