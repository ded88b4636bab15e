"""The arm: robots from URDF, the Slotine–Li regressor, base parameters, payloads."""
