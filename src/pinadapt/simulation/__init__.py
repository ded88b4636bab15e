"""The closed loop: the RK4 simulation, plants and ready-made experiments."""
