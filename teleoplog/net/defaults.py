"""Defaults of the live UDP tools, in a module of their own so that the command line
shows them without importing the network stack."""

DEFAULT_HELLO_INTERVAL_S = 1.0
"""Seconds between two HELLO packets (the channel names) of `teleoplog stream`."""

DEFAULT_FLUSH_INTERVAL_S = 1.0
"""Seconds between two flushes to disk of `teleoplog record udp`'s log."""
