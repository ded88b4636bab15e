"""The command line: one module per command, the shared helpers and the output files."""
