"""Plants other than cars: the stick-slip stage (`friction`, `positioning`), the tractor half-car (`halfcar`) and
the flat-track tire rig (`tire_rig`)."""
