"""highway-env adapters: a chassis-gym track as a highway-env road network (`track`) and the planar car as a
highway-env vehicle (`vehicle`)."""
