"""One module per area of the CLI; each exposes COMMANDS, a list of click commands."""
