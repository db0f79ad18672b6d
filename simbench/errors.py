"""Errors meant for the user: one line, naming the field and what is allowed."""


class ConfigError(ValueError):
    """A config, preset or input that cannot be used; the message is one line."""
