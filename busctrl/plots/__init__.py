"""busctrl's figures, in one place: the command line, the report and the result objects draw with these.

=============================  ======================================================
``busctrl.plots.frequency``    Bode plots by signal name, seat amplitudes, the Hz axis
``busctrl.plots.psd``          response PSDs on the random road
``busctrl.plots.road``         road profiles, their PSD, seat time histories
``busctrl.plots.seats``        the paper's three-panel seat figures
``busctrl.plots.comparison``   the strategies' comparison (``Comparison.plot``)
=============================  ======================================================

One rule for frequency axes: rad/s on the primary (bottom) axis, Hz on a secondary axis on
top (:func:`busctrl.plots.frequency.add_hz_axis`); power spectral densities stay per Hz.
"""
