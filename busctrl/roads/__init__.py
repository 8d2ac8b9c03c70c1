"""Example road profiles shipped with busctrl (read them with :func:`busctrl.road.measured.example_profile`).

Both are **synthetic** (each file's header says how it was made), small enough to ship, and realistic
enough to try every road command on:

=========================  ================================================================
``iso_c_200m.csv``         200 m of an ISO 8608 class C road (w = 2) at 50 mm spacing, two
                           tracks sharing their long waves (coherence falling with wavenumber)
``city_street_300m.csv``   300 m of a smooth city street (class A, w = 2.5) at 100 mm spacing
=========================  ================================================================

``python -m busctrl.roads._make`` writes them again (seeded: the same files every time).
"""
