"""Analyses of a built bus: modes, frequency response, random-road statistics, comfort.

Every analysis takes a :class:`busctrl.Bus` first (the vehicle, its absorbers, damped or not; a
vehicle or ``None`` is built into one): :func:`~busctrl.modal_analysis`, :func:`~busctrl.seat_rms`
(the one random-road seat RMS), :func:`~busctrl.harmonic_road_response` (the one harmonic-road
amplitude), :func:`~busctrl.simulate` (the one simulation), :func:`~busctrl.comfort_map`,
:func:`~busctrl.comfort_sweep`. The functions that work on any system with the bus's signals
also take a python-control system, e.g. a closed loop.

=========================================  ==================================================
:mod:`busctrl.analysis.modes`              natural frequencies, mode shapes, damped poles
:mod:`busctrl.analysis.frequency`          fast frequency response, the harmonic road
:mod:`busctrl.analysis.seatamplitude`      seat amplitudes on the harmonic road as a result
:mod:`busctrl.analysis.quadrature`         the spectral integrator: nodes, weights, refinement
:mod:`busctrl.analysis.psd`                response PSDs on the random road (``ResponsePSD``)
:mod:`busctrl.analysis.spectral`           RMS by the spectral method (PSD over the band)
:mod:`busctrl.analysis.covariance`         road-driven state space, Lyapunov covariance, H2
:mod:`busctrl.analysis.simulation`         fast exact time simulation on synthesized roads
:mod:`busctrl.analysis.montecarlo`         seat statistics from a simulated random road
:mod:`busctrl.analysis.seatstats`          per-seat statistics as a result (``SeatStatistics``)
:mod:`busctrl.analysis.seatrms`            seat RMS by one of the three methods
:mod:`busctrl.analysis.methodcomparison`   the three methods side by side
:mod:`busctrl.analysis.comfort`            ISO 2631-1 weightings and comfort metrics
:mod:`busctrl.analysis.bodyseat`           the body-to-seat engine: seats and floor points
                                           from the body's motion
:mod:`busctrl.analysis.comfortmap`         comfort at every seat and over the floor
:mod:`busctrl.analysis.sweepgrid`          a sweep's grid: roads, speeds, loads, samples
:mod:`busctrl.analysis.executors`          where a sweep's batches run: here, processes, Dask
:mod:`busctrl.analysis.tables`             tables to Parquet or CSV, atomically
:mod:`busctrl.analysis.sweepresult`        a sweep's result: rows, summary, correlations
:mod:`busctrl.analysis.sweep`              comfort over speeds, roads, loads and uncertain
                                           parameters
:mod:`busctrl.analysis.validity`           a simulated statistic's standard error; the
                                           linear model's range (wheels on the road)
=========================================  ==================================================
"""
