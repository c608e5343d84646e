"""Shared by the report tests."""

import pytest

import standoff.report.compare as compare


@pytest.fixture(autouse=True)
def few_gif_frames(monkeypatch):
    """Comparison GIFs of 4 frames: the tests check the writer and the links, and every frame is
    drawn by the same code (the report's 60 frames took most of these tests' time)."""
    monkeypatch.setattr(compare, "GIF_FRAMES", 4)
