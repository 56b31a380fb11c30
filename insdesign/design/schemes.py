"""The built-in indexing schemes a design names (``rotation.scheme``), as data.

Each scheme is a sequence of ``(axis, turn [deg])``; :data:`SCHEME_TIMINGS` holds the
published timing of the sourced ones and :data:`SCHEME_SOURCES` where each comes from.
The law that runs them is :class:`insdesign.models.rotation.Indexing`.
"""

from __future__ import annotations

import math

from insdesign.core.errors import DesignError

__all__ = ["SCHEMES", "SCHEME_TIMINGS", "SCHEME_SOURCES"]


#: Built-in indexing schemes: sequences of (axis, turn [deg]). Single-axis schemes turn
#: about the inner (vertical) axis; the dual-axis schemes alternate inner (z) and outer
#: (x) turns. Where each comes from (:data:`SCHEME_SOURCES` holds the same, as data):
#:
#: - ``2-position``: 0 -> 180 -> 0 deg (+180, -180): the two-position rotation-stop
#:   scheme, the simplest that cancels a constant horizontal bias during its dwells.
#: - ``4-position``: the classic four-position rotation-stop sequence A(0) -> C(180)
#:   -> D(270) -> B(90) -> A: +180, +90, -180, -90 deg (the four-position scheme of
#:   single-axis ship RINS; rule: visit four headings 90 deg apart with reversing turns
#:   so that the cable unwinds). Its dwells cancel a constant horizontal bias exactly,
#:   but its turns do not: the two 180 deg turns are centred on 90 and 180 deg and leave
#:   a residual of order rotate_time / period (see :func:`insdesign.analyses.modulation.analyze`).
#: - ``8-position``: the 4-position sequence, then -180, +90, +180, -90 deg
#:   (0 -> 180 -> 270 -> 90 -> 0 -> -180 -> -90 -> 90 -> 0). The second half visits
#:   the same four headings with its 180 deg turns centred on 270 and 0 deg, which
#:   cancels the 4-position turn residual exactly (swing -180..270 deg, so a 450 deg
#:   cable or slip rings). Constructed here for that property (rule: repeat the
#:   sequence mirrored so that each turn's residual meets its opposite); it is one of
#:   several 8-position sequences in use.
#: - ``8-position-dual``: Z+ X+ Z- X-, then X- Z- X+ Z+ (each 180 deg): the first half
#:   of the 16-position scheme below, a dual-axis sequence that cancels the constant
#:   biases of all three axes (the vertical one by the outer turns) over eight
#:   positions, but not every rectification term of the turns.
#: - ``16-position``: the package's own dual-axis sixteen-turn sequence, built by the
#:   rule of Yuan, Liao & Han, "Error compensation of an optical gyro INS by multi-axis
#:   rotation", Meas. Sci. Technol. 23 (2012) 025102: 180 deg turns alternating inner
#:   (z) and outer (x) axes, in the orders Z+ X+ Z- X-, then X- Z- X+ Z+ (reversed
#:   order, opposite directions), then those eight with every direction reversed (it
#:   reverses within the cycle; the published sequence users compare against is
#:   ``psins-16``). It cancels the mean of the constant biases on all three axes and the
#:   mean *drift* of the scale-factor, asymmetry and misalignment rectification, but not
#:   what the turn steps leave through the dwells: a z-gyro scale factor ``k`` leaves a
#:   persistent heading error of ``2 pi k`` (1.3 arcsec per ppm, 60 s dwells), and the
#:   misalignments persistent tilts (see
#:   :attr:`insdesign.analyses.modulation.ModulationResult.rate_offset`).
#: - ``psins-16``, ``psins-16-original``, ``psins-1axis-4``: the published PSINS
#:   sequences, added below with their source's timing (:data:`SCHEME_TIMINGS`).
SCHEMES: dict[str, tuple[tuple[str, float], ...]] = {
    "2-position": (("z", 180.0), ("z", -180.0)),
    "4-position": (("z", 180.0), ("z", 90.0), ("z", -180.0), ("z", -90.0)),
    "8-position": (("z", 180.0), ("z", 90.0), ("z", -180.0), ("z", -90.0),
                   ("z", -180.0), ("z", 90.0), ("z", 180.0), ("z", -90.0)),
    "8-position-dual": (("z", 180.0), ("x", 180.0), ("z", -180.0), ("x", -180.0),
                        ("x", -180.0), ("z", -180.0), ("x", 180.0), ("z", 180.0)),
    "16-position": (("z", 180.0), ("x", 180.0), ("z", -180.0), ("x", -180.0),
                    ("x", -180.0), ("z", -180.0), ("x", 180.0), ("z", 180.0),
                    ("z", -180.0), ("x", -180.0), ("z", 180.0), ("x", 180.0),
                    ("x", 180.0), ("z", 180.0), ("x", -180.0), ("z", -180.0)),
}


#: The 16 rows of ``demos/test_RSINS_2_axis.m`` of PSINS (Gongmin Yan, github
#: WangShanpeng/PSINS, release 2024.11.09), as (axis, turn [deg]) about the axes of the
#: sensor block itself, before its "improved-16" reordering: ``z`` rows are its
#: ``0,0,1`` rows; ``y`` rows its ``1,0,0`` rows, which the demo turns about y
#: (``paras(:,2:3) = paras(:,[3,2])``, "change to Y-Z").
_PSINS_16_ROWS = (("z", 180.0), ("y", -180.0), ("z", 180.0), ("y", -180.0),
                  ("y", -180.0), ("z", 180.0), ("y", -180.0), ("z", 180.0),
                  ("z", -180.0), ("y", 180.0), ("z", -180.0), ("y", 180.0),
                  ("y", 180.0), ("z", -180.0), ("y", 180.0), ("z", -180.0))
#: The demo's "improved-16" reordering of rows 9-16: ``paras(9:16,:) =
#: paras([10,9,12,11,14,13,16,15],:)`` (1-based).
_PSINS_IMPROVED = (0, 1, 2, 3, 4, 5, 6, 7, 9, 8, 11, 10, 13, 12, 15, 14)


def _gimbal_rows(block_rows):
    """PSINS rows (turns about the block's own z and y axes) as turns of this package's
    table (inner z, outer x fixed in the body).

    The block frames are matched by a quarter turn about z (this package's block x is
    the PSINS block y, its y the PSINS -x), so a PSINS y turn is a turn about the block's
    own x. The inner axis carries the block, so a turn about the block's z is an inner
    turn; a turn through ``theta`` about the block's own x, made with the inner axis at
    ``alpha`` (a multiple of 180 deg here), is the outer turn ``theta cos(alpha)``.
    """
    alpha, out = 0.0, []
    for ax, deg in block_rows:
        if ax == "z":
            out.append(("z", deg))
            alpha += deg
        else:
            c = round(math.cos(math.radians(alpha)))
            if abs(c) != 1:   # pragma: no cover - a table of the source never does this
                raise DesignError("a block-axis turn needs the inner axis at a multiple "
                                  "of 180 deg", "rotation.scheme")
            out.append(("x", c * deg))
    return tuple(out)


SCHEMES.update({
    "psins-16": _gimbal_rows(tuple(_PSINS_16_ROWS[i] for i in _PSINS_IMPROVED)),
    "psins-16-original": _gimbal_rows(_PSINS_16_ROWS),
    "psins-1axis-4": (("z", 180.0), ("z", -180.0), ("z", -180.0), ("z", 180.0)),
})

#: The published timing of the sourced schemes: ``rotate_time`` and ``dwell`` (the rest
#: between two turns) [s], ``lead`` (the rest before the first turn) [s], the turn
#: ``profile`` and its ``smoothing`` [s] (see :class:`Indexing`). PSINS' rows rest
#: ``T0`` before and ``T1`` after each turn (``attrottt``), so the dwell between turns is
#: ``T1 + T0`` and the cycle begins with a rest of ``T0``; its turns run at a constant
#: rate (the angle a linear ramp) smoothed by ``filtfilt`` with a first-order filter of
#: time constant ``10 ts`` = 1 s (``ar1coefs(ts, 10*ts)``, ``ts`` = 0.1 s).
SCHEME_TIMINGS: dict[str, dict[str, float | str]] = {
    "psins-16": {"rotate_time": 315.6, "dwell": 315.6, "lead": 157.8,
                 "profile": "constant-rate", "smoothing": 1.0},
    "psins-16-original": {"rotate_time": 315.6, "dwell": 315.6, "lead": 157.8,
                          "profile": "constant-rate", "smoothing": 1.0},
    "psins-1axis-4": {"rotate_time": 30.0, "dwell": 60.0, "lead": 30.0,
                      "profile": "constant-rate", "smoothing": 1.0},
}

#: Where each built-in scheme comes from: ``"published"`` with its citation, or
#: ``"rule"`` with the rule it is derived from.
SCHEME_SOURCES: dict[str, dict[str, str]] = {
    "2-position": {"kind": "rule", "source": "two-position rotation-stop: dwell at 0 and "
                                             "180 deg, turning back and forth"},
    "4-position": {"kind": "rule", "source": "four-position rotation-stop of single-axis "
                                             "RINS: headings 0, 180, 270, 90 deg with "
                                             "reversing turns"},
    "8-position": {"kind": "rule", "source": "the 4-position sequence followed by its "
                                             "mirror, whose turns cancel its turn "
                                             "residual (constructed in insdesign)"},
    "8-position-dual": {"kind": "rule", "source": "first half of the 16-position rule "
                                                  "of Yuan, Liao & Han (2012)"},
    "16-position": {"kind": "rule", "source": "construction rule of Yuan, Liao & Han, "
                                              "Meas. Sci. Technol. 23 (2012) 025102 "
                                              "(the published table was not retrieved)"},
    "psins-16": {"kind": "published",
                 "source": "PSINS (Gongmin Yan), github WangShanpeng/PSINS, "
                           "demos/test_RSINS_2_axis.m with base/imu/attrottt.m",
                 "taken": "the 16 rows of paras (axis, +-180 deg) with the 'improved-16' "
                          "reordering of rows 9-16 and the y-z axis swap; RT = 20 s, "
                          "ST = 10 s with s = 6*1.315*2 s: 315.6 s turns at a constant "
                          "rate, 157.8 s rests before and after each; the 1-s zero-phase "
                          "smoothing of attrottt"},
    "psins-16-original": {"kind": "published",
                          "source": "PSINS, demos/test_RSINS_2_axis.m (as psins-16)",
                          "taken": "the same 16 rows in the demo's table order, before its "
                                   "'improved-16' reordering; the same timing"},
    "psins-1axis-4": {"kind": "published",
                      "source": "PSINS, demos/test_RSINS_1_axis.m with "
                                "base/imu/attrottt.m",
                      "taken": "+180, -180, -180, +180 deg about z; RT = 30 s turns at a "
                               "constant rate, ST = 30 s rests before and after each; the "
                               "1-s zero-phase smoothing of attrottt"},
}
