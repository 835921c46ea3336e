"""Tires and the wheel: slip and λ-μ curves (`curves`), combined slip and the λ-Method (`combined_slip`), wheel
rotation and the in-wheel motor (`wheel`)."""
