"""The torch device scripts use unless told otherwise: cuda > mps > cpu."""

import sys


def best_device() -> str:
    """"cuda" when a CUDA GPU is usable, else "mps" (Apple silicon), else "cpu"."""
    import torch

    if torch.cuda.is_available():
        return "cuda"
    if torch.backends.mps.is_available():
        return "mps"
    return "cpu"


if __name__ == "__main__":  # `python -m lerobot_ghcbc.device` prints it, for shell scripts
    print(best_device(), file=sys.stdout)
