"""Absorber and seat design: the paper's method (:mod:`busctrl.design.paper`) and beyond."""
