"""Seat devices and controllers: passive, semi-active, LQR and LQG, and their comparison.

Not named ``control`` on purpose: that would shadow python-control.
"""
