"""The Sawyer MJCF world, shipped as package data (see README.md in this folder)."""
