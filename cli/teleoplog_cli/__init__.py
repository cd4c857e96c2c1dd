"""The `teleoplog` command line: thin click commands, each a call into the library."""
