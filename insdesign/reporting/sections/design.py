"""The design section: every parameter of the normalised design, and the assumptions."""

from __future__ import annotations

from insdesign.core.conventions import frames_text
from insdesign.core.format import fmt
from insdesign.design import SCHEMA
from insdesign.design.imu_keys import grade_source
from insdesign.models.error_model.pinson import BARO_DAMPING, BARO_NATURAL_FREQUENCY
from insdesign.models.imu import spec as sensors
from insdesign.presentation.covariance import alignment_text
from insdesign.presentation.simulation import simulation_info
from insdesign.reporting.document import FigureBlock, Heading, Paragraph, Table, subaxes
from insdesign.reporting.sections.common import Section

#: dimension of each section of the design, shown as a sub-heading
_DESIGN_PARTS = (("mission", "Mission"), ("imu", "IMU (1 sigma per sensor axis)"),
                 ("rotation", "Rotation law"), ("turntable", "Turntable (inner, outer)"),
                 ("analysis", "Analysis settings"), ("requirements", "Requirements"))


def design_section(design, ctx) -> Section:
    """Every parameter of the normalised design, with units, and the assumptions.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose every key is listed as normalised (``design.normalized()``) and
        in SI (``design.si()``), with its source, overrides, IMU noise and assumptions
        (frames, vertical channel, reversal rule, IMU grade).
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"covariance"`` and
        ``"simulation"`` give the initial alignment each assumed (left out when they
        gave no result).

    Returns
    -------
    Section
        Key ``"design"``, titled "The design": its page blocks, and every number shown [SI]
        with its unit.
    """
    s = Section("design", "The design")
    norm = design.normalized()
    s.numbers["normalized"] = norm
    s.numbers["si"] = design.si()
    from insdesign.presentation.design import check_json
    s.units.update(check_json(design, SCHEMA)["units"])     # as `insdesign check --json`
    s.blocks.append(Paragraph(
        f"Design '{design.name}' from {design.source}"
        + (f", with overrides {', '.join(design.overrides)}" if design.overrides else "")
        + ". Values as normalised by 'insdesign check' (each loads back as is); "
        "keys not listed are not set."))

    def flat(prefix, d):
        for k, v in d.items():
            key = f"{prefix}.{k}"
            if isinstance(v, dict):
                yield from flat(key, v)
            else:
                yield key, v

    for sec, title in _DESIGN_PARTS:
        rows = []
        for key, v in flat(sec, norm.get(sec, {})):
            doc = SCHEMA[key].doc if key in SCHEMA else ""
            if key == "mission.segments":
                continue
            if isinstance(v, list):
                v = ", ".join(str(x) for x in v) if v else "(none)"
            rows.append([key.split(".", 1)[1], str(v), doc])
        if rows:
            s.blocks.append(Table(["key", "value", "meaning"], rows, widths=[2.2, 2.0, 4.2],
                                  caption=f"{title}.", align=["l", "l", "l"], size=7.5))
        if sec == "imu":
            _imu_noise(s, design)
        if sec == "mission" and norm["mission"].get("segments"):
            seg_rows = []
            for i, seg in enumerate(norm["mission"]["segments"]):
                extra = ", ".join(f"{k} {v}" for k, v in seg.items()
                                  if k not in ("kind", "duration"))
                seg_rows.append([str(i + 1), seg["kind"], seg["duration"], extra or "-"])
            s.blocks.append(Table(["#", "segment", "duration", "change"], seg_rows,
                                  widths=[0.5, 1.5, 1.5, 3.5],
                                  caption="Flight segments (straight flight fills the "
                                          "rest of the mission).",
                                  align=["r", "l", "r", "l"], size=7.5))

    # assumptions
    s.blocks.append(Heading("Assumptions", 2))
    frames = frames_text()
    s.blocks.append(Paragraph("Frames (insdesign conventions): " + frames, size=8))
    vc = design.analysis.vertical_channel
    # one loop: its constants and gains live in error_model.pinson, which the nonlinear
    # mechanisation (strapdown) uses too
    loop = (f"a second-order loop on the baro-altitude difference with natural "
            f"frequency {BARO_NATURAL_FREQUENCY:g} rad/s and damping "
            f"{BARO_DAMPING:.4g} in the error model and the same loop in the nonlinear "
            f"simulation")
    s.put("baro_natural_frequency", BARO_NATURAL_FREQUENCY, "rad/s")
    s.put("baro_damping", BARO_DAMPING, "1")
    vc_text = {"baro-damped": f"damped by {loop}; an error-free barometric altitude",
               "free": "free (pure inertial; it diverges over long missions)",
               "none": "left out of the error model (horizontal channels only)"}[vc]
    s.blocks.append(Paragraph(f"Vertical channel: {vc} - {vc_text}.", size=8))
    r = design.rotation
    rule = ("the lagged reversing law of the comparison is the paper's real uniform law: "
            "6 deg/s commanded through 360 deg, reversal commanded on reaching the angle "
            "limits 0 / 360 deg, first-order rate lag tau = 10 s (this reading gives the "
            "paper's 22 %)")
    if r.law == "lagged-reversing":
        rule += ("; this design's own law reverses on "
                 + ("reaching its angle limits" if r.reversal == "angle" else
                    f"a timer every {fmt(r.reversal_interval, 's')}")
                 + f", with tau = {fmt(r.tau, 's')}")
    s.blocks.append(Paragraph(f"Reversal rule: {rule}.", size=8))
    al = []
    cov, _ = ctx.try_get("covariance")
    if cov is not None and "initial_alignment" in cov["settings"]:
        al.append(f"covariance analysis and Monte Carlo: {alignment_text(cov['settings'])}")
    sim, _ = ctx.try_get("simulation")
    if sim is not None and "initial_alignment" in sim["info"]:
        al.append(f"nonlinear simulation: "
                  f"{simulation_info(sim['info'])['initial_alignment']}")
    if al:
        s.numbers["assumptions_initial_alignment"] = al
        s.blocks.append(Paragraph("Initial alignment - " + "; ".join(al)
                                  + ". This isolates the free-inertial growth that the "
                                    "rotation is meant to bound.", size=8))
    s.blocks.append(Paragraph(f"IMU grade '{design.imu.grade}': "
                              f"{grade_source(design.imu.grade)}.", size=8))
    s.numbers["assumptions"] = {"frames": frames, "vertical_channel": vc,
                                "reversal_rule": rule,
                                "imu_grade_source": grade_source(design.imu.grade)}
    return s


def _imu_noise(s: Section, design) -> None:
    """The IMU's noise as a datasheet shows it: the model Allan deviation of each triad
    (:mod:`insdesign.models.imu.allan`), a table of its terms and the figure."""
    from insdesign.models.imu.allan import FLICKER_FLOOR, GM_PEAK, GM_PEAK_TAU, imu_allan
    from insdesign.presentation.allan import allan_rows, plot_allan
    models = imu_allan(sensors.ImuSpec.from_design(design))
    for k, m in models.items():
        floor, tf = m.floor()
        s.put(f"allan_{k}_floor", floor.tolist(), "rad/s" if k == "gyro" else "m/s^2")
        s.put(f"allan_{k}_floor_tau", tf.tolist(), "s")
        s.put(f"allan_{k}_rrw", m.rrw.tolist(),
              "rad/s/sqrt(s)" if k == "gyro" else "m/s^2/sqrt(s)")
    s.blocks.append(Table(
        ["sensors", "white noise N", "bias instability (Allan peak)", "Gauss-Markov",
         "rate random walk K"], allan_rows(models), widths=[1.3, 1.4, 2.0, 1.7, 1.6],
        caption=("Sensor noise as a datasheet gives it (IEEE Std 952): the Allan "
                 "deviation is N / sqrt(tau) for white noise, K sqrt(tau / 3) for a rate "
                 "random walk, and a first-order Gauss-Markov bias (sigma, T) peaks at "
                 f"{GM_PEAK:.4f} sigma at tau = {GM_PEAK_TAU:.4f} T, which the package "
                 "takes as the datasheet's bias instability (its Allan floor; an IEEE "
                 f"flicker coefficient B has a floor of {FLICKER_FLOOR:.3f} B)."),
        align=["l", "r", "r", "r", "r"], size=7.5))

    def draw(fig, rect):
        axs = subaxes(fig, rect, 1, 2, wspace=0.09)
        plot_allan(models, axes=axs)
    s.blocks.append(FigureBlock(draw, height=2.8, caption=(
        "Allan deviation of the specified sensors (the model's closed form, one curve per "
        "triad or group of axes with the same spec): the sum of the white noise (slope "
        "-1/2), Gauss-Markov bias and rate random walk (slope +1/2) terms, each drawn "
        "thin; the point marks the bias instability (the Gauss-Markov peak). Checked in "
        "the tests against the simulated sensor output with allantools.")))
