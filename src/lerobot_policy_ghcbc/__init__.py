"""Discovery shim: LeRobot imports the distribution name `lerobot_policy_ghcbc` at CLI start-up."""

from lerobot_ghcbc import *  # noqa: F403  (importing registers the policy, env config and gym ids)
