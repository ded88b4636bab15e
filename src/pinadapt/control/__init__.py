"""Control: the controller, parameterisations, gains and desired trajectories."""
