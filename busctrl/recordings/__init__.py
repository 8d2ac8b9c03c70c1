"""Recorded accelerations: reading them, ISO 2631-1 evaluation, and the model calibrated to them.

A layer above :mod:`busctrl.analysis` (it uses the ISO 2631-1 weightings and the model's
predicted spectra) and below :mod:`busctrl.design`.

- :mod:`~busctrl.recordings.read`: CSV and ASAM MDF files into a :class:`Recording`;
- :mod:`~busctrl.recordings.weighting`: the ISO 8041-1 digital weightings and their tolerances;
- :mod:`~busctrl.recordings.evaluate`: :func:`evaluate`, the ISO 2631-1 evaluation;
- :mod:`~busctrl.recordings.assess`: health zones and the Directive 2002/44/EC exposure.
"""

from busctrl.recordings.evaluate import Evaluation, evaluate
from busctrl.recordings.read import read_csv, read_mdf, read_recording
from busctrl.recordings.recording import ChannelProblem, Recording

__all__ = ["ChannelProblem", "Evaluation", "Recording", "evaluate", "read_csv", "read_mdf", "read_recording"]
