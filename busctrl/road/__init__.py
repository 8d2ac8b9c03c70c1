"""The road: random profiles, what each wheel sees, and the road as a filter.

=====================================  ==================================================
:mod:`busctrl.road.profiles`           random roads (the paper's eq. 23, ISO 8608), synthesis
:mod:`busctrl.road.inputs`             wheels, tracks, axle delays, harmonic road inputs
:mod:`busctrl.road.shaping`            road shaping filters, Padé axle delays
:mod:`busctrl.road.measured`           measured profiles per wheel track, read from and written to files
:mod:`busctrl.road.iri`                the International Roughness Index (ASTM E1926)
:mod:`busctrl.road.iso8608_fit`        the ISO 8608 class of a profile: its PSD fitted by a power law
:mod:`busctrl.road.assessment`         what a measured road is: IRI, RMS, class per track and segment
:mod:`busctrl.road.events`             road events: speed humps and tables, potholes, steps, cleats
:mod:`busctrl.road.driven`             driving a measured profile or events; a measured road's track spectrum
:mod:`busctrl.road.crg`                OpenCRG files (``.crg``), read and written
:mod:`busctrl.road.spec`               one road by name or spec (``--road``)
=====================================  ==================================================
"""
