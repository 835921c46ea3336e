"""Physical limits and oracles: the minimum-time bang-bang plan (`minimum_time`) and the friction-circle limit
through an arc (`cornering`)."""
