"""Data layer: the VoD layout on disk, calibration frames, the mini-VoD generator, splits, index sets."""
