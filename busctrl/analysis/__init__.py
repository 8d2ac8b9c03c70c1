"""Analyses of a built bus: modes, frequency response, random-road statistics, comfort.

=====================================  ==================================================
:mod:`busctrl.analysis.modes`          natural frequencies, mode shapes, damped poles
:mod:`busctrl.analysis.frequency`      fast frequency response, the harmonic road
:mod:`busctrl.analysis.spectral`       response PSDs, the spectral integrator, seat RMS
:mod:`busctrl.analysis.covariance`     road-driven state space, Lyapunov covariance, H2
:mod:`busctrl.analysis.simulation`     fast exact time simulation on synthesized roads
:mod:`busctrl.analysis.comfort`        ISO 2631-1 weightings and comfort metrics
:mod:`busctrl.analysis.comfortmap`     comfort at every seat and over the floor
:mod:`busctrl.analysis.sweep`          comfort over speeds, roads, loads and uncertain
                                       parameters
=====================================  ==================================================
"""
