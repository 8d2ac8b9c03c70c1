"""The vehicle and its model: what the bus is, and the python-control system built from it.

=====================================  ==================================================
:mod:`busctrl.model.vehicle`           :class:`~busctrl.model.vehicle.Vehicle` (body, axles,
                                       seats), vehicle files, the example vehicles
:mod:`busctrl.model.parameters`        :class:`~busctrl.model.parameters.Absorber`, the
                                       paper's flat ``BusParameters``
:mod:`busctrl.model.blocks`            rigid-body and spring-damper blocks
:mod:`busctrl.model.layout`            where bodies, points and elements sit
:mod:`busctrl.model.bus`               :func:`~busctrl.model.bus.build_bus`: the interconnection
:mod:`busctrl.model.matrices`          M, C, K assembled directly (the independent check)
=====================================  ==================================================
"""
