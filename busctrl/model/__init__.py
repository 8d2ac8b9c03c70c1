"""The vehicle and its model: what the bus is, and the python-control system built from it.

=====================================  ==================================================
:mod:`busctrl.model.vehicle`           :class:`~busctrl.model.vehicle.Vehicle` and its parts
                                       (body, axles, seats, wheels)
:mod:`busctrl.model.vehicle_io`        vehicle files (:func:`~busctrl.model.vehicle_io.load_vehicle`),
                                       the example vehicles, the paper's bus
:mod:`busctrl.model.parameters`        the paper's flat ``BusParameters``, its ``[bus]`` files,
                                       and its conversion to and from a ``Vehicle``
:mod:`busctrl.model.absorber`          :class:`~busctrl.model.absorber.Absorber`, the paper's
                                       absorbers, absorber files
:mod:`busctrl.model.quantities`        validated SI quantities (the check every value passes)
:mod:`busctrl.model.toml_files`        reading a TOML file safely, writing one atomically
:mod:`busctrl.model.blocks`            rigid-body and spring-damper blocks
:mod:`busctrl.model.layout`            where bodies, points and elements sit
:mod:`busctrl.model.bus`               :func:`~busctrl.model.bus.build_bus`: the interconnection
:mod:`busctrl.model.seat_chain`        each seat's chain (cushion, seat mass, absorber)
:mod:`busctrl.model.matrices`          M, C, K assembled directly (the independent check)
=====================================  ==================================================

Within the package each module imports only those it builds on: ``quantities`` and
``toml_files`` first, then ``absorber``, ``vehicle``, ``parameters``, ``vehicle_io``, and
the model (``layout``, ``blocks``, ``matrices``, ``seat_chain``, ``bus``) last.
"""
