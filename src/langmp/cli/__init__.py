"""The ``langmp`` command line, the top layer: one module per command, nothing below imports it."""
