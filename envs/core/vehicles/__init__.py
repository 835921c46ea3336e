"""Vehicle models and their parameters: the straight-line car (`longitudinal`), the planar car (`planar`), its
steering actuator (`steering`) and the car presets (`presets`)."""
