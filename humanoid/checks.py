"""Every check of a clip in one call: contacts, balance and the gait figures.

:func:`evaluate` is what ``humanoid check`` runs on any file and what every generator's report
starts from (a generator adds its own checks with ``+``): one :class:`~humanoid.report.Report`.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from .balance import G, balance_checks
from .contacts import ContactSchedule, contact_checks, detect_contacts
from .cycle_events import natural_gait_figures
from .errors import HumanoidError
from .gait import NORMAL_GAIT, GaitNorm, gait_figures
from .ground import Ground
from .posed import PosedClip
from .report import Report

__all__ = ["evaluate"]


def evaluate(
    posed: PosedClip,
    *,
    schedule: ContactSchedule | None = None,
    ground: Ground | None = None,
    g: float = G,
    joints: Mapping[str, str | Sequence[str]] | None = None,
    norms: Sequence[GaitNorm] = NORMAL_GAIT,
    roles: Mapping[str, str] | None = None,
) -> Report:
    """Every check and figure on one posed clip.

    Parameters
    ----------
    posed : PosedClip
        The clip posed on the skeleton to measure (which may carry more sites than
        ``clip.skeleton``, e.g. sole sites added for a file from elsewhere).
    schedule : ContactSchedule, optional
        The planned contacts; :func:`~humanoid.contacts.detect_contacts` (documented
        defaults) if omitted.
    ground : Ground, optional
        Flat at 0 by default.
    g : float
        Gravity, m/s².
    joints : mapping, optional
        Joint names for :func:`~humanoid.gait.gait_figures`.
    norms : sequence of GaitNorm
        The bands the gait figures are judged by (normal level walking by default).
    roles : mapping, optional
        Role → joint or site name (:attr:`humanoid.survey.Annotation.roles`) for the natural-gait
        figures of the mean cycle; by H-Anim name when omitted.

    Returns
    -------
    Report
        :func:`~humanoid.contacts.contact_checks`, :func:`~humanoid.balance.balance_checks`
        (skipped, with a note, when the skeleton has no segment masses) and
        :func:`~humanoid.gait.gait_figures` (skipped, with a note, when the clip has no
        two-footed gait to measure) and :func:`~humanoid.cycle_events.natural_gait_figures`
        (the mean cycle's events, the RMS against CMU 07_01, the CMP–ZMP separation, pops).
    """
    ground = Ground() if ground is None else ground
    notes = []
    if schedule is None:
        schedule = detect_contacts(posed, ground)
        notes.append("contacts detected from the motion (height ≤ 10 mm, horizontal speed < 0.15 m/s, runs ≥ 3 frames)")
    report = Report(notes=tuple(notes)) + contact_checks(posed, schedule, ground)
    if posed.com is not None:
        report = report + balance_checks(posed, schedule, ground, g=g)
    else:
        report = report + Report(notes=("no segment masses: the balance checks (ZMP, CoM, capture point) were skipped",))
    try:
        gait = gait_figures(posed, schedule, ground, joints=joints, norms=norms)
    except HumanoidError as exc:  # e.g. not two feet, or joints the rig does not have
        report = report + Report(notes=(f"gait figures skipped: {exc}",))
    else:
        report = report + gait.report
    return report + natural_gait_figures(posed, schedule, roles=roles, g=g)
