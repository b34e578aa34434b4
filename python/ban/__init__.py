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
    Recovery,
    SkeletonError,
    methods,
    read,
    recover,
    write,
)

__all__ = [
    "__version__", "Error", "ParseError", "SkeletonError", "ArgumentError", "IoError", "CheckpointError",
    "LimitError", "DataError", "InternalError", "Motion", "Recovery", "methods", "read", "write", "recover",
    "corrupt", "score",
]


def corrupt(motion, protocol="random", *, seed):
    """A copy of `motion` damaged by a seeded protocol, as `ban corrupt` does: "random", "random:0.2",
    "long-gap", "long-gap:1.5", "long-gap:1.5:lhumerus", "extremity:1.5", "long-random:0.4" or
    "observed" (see ban/masking.hpp). Already-missing samples stay missing."""
    from . import _eval
    return _eval.corrupt(motion, protocol, seed=seed)


def score(truth, recovered, damaged):
    """Recovery errors over the samples `damaged` lacks and `truth` has, in the truth's units, as
    `ban score` reports them: a dict with rmse, mean_position_error, bone_length_error and bone_error
    (None without bones), entries, frames and units."""
    from . import _eval
    return _eval.score(truth, recovered, damaged)
