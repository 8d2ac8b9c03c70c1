"""Vehicle files shipped with busctrl (read them with :func:`busctrl.example_vehicle`)."""
