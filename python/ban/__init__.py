"""libban for Python: read, write and fill the gaps of motion-capture clips.

Positions are float64 NumPy arrays [frames, joints, 3] with NaN where a sample is missing (all
three coordinates). See docs/python.md.

    import ban
    clip = ban.read("09_01.amc", asf="09.asf")
    damaged = ban.corrupt(clip, "long-gap:0.5", seed=1)
    r = ban.recover(damaged, max_gap=2.0)
    print(ban.score(clip, r.motion, damaged)["rmse"], r.gaps[0])
    ban.write(r.motion, "filled.csv")
"""

from ._core import (  # noqa: F401
    __version__,
    ArgumentError,
    CheckpointError,
    DataError,
    Error,
    InternalError,
    IoError,
    LimitError,
    Motion,
    ParseError,
    corrupt,
    score,
    Recovery,
    SkeletonError,
    methods,
    read,
    recover,
    write,
    _installed_models,
)

__all__ = [
    "__version__", "Error", "ParseError", "SkeletonError", "ArgumentError", "IoError", "CheckpointError",
    "LimitError", "DataError", "InternalError", "Motion", "Recovery", "methods", "read", "write", "recover",
    "corrupt", "score", "models",
]


def models():
    """The installed model sets, as `ban models` lists them: one dict per set with tag, network
    (the BAN model file), lstm and dictionary (None when the set has none), joints, fps,
    clip_fills, and from its card (None without one) name, data, licence and held_out.
    ban.recover picks among them by the clip's joints."""
    return _installed_models()
