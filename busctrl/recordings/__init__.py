"""Recorded accelerations: reading them, ISO 2631-1 evaluation, and the model calibrated to them.

A layer above :mod:`busctrl.analysis` (it uses the ISO 2631-1 weightings and the model's
predicted spectra) and below :mod:`busctrl.design`.
"""
