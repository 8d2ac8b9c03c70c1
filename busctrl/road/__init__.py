"""The road: random profiles, what each wheel sees, and the road as a filter.

=====================================  ==================================================
:mod:`busctrl.road.profiles`           random roads (the paper's eq. 23, ISO 8608), synthesis
:mod:`busctrl.road.inputs`             wheels, tracks, axle delays, harmonic road inputs
:mod:`busctrl.road.shaping`            road shaping filters, Padé axle delays
:mod:`busctrl.road.measured`           measured profiles per wheel track, read from and written to files
:mod:`busctrl.road.iri`                the International Roughness Index (ASTM E1926)
=====================================  ==================================================
"""
