"""Evaluation beyond lerobot-eval's success rate: failure categories, a robustness suite, checkpoint
checks against the env, and the blind floor (the demos' mean trajectory replayed without observations)."""
