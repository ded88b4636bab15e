"""Excitation: which parameters a motion excites, and motions designed to excite them all."""
