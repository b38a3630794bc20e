"""The one exception type for bad input; the CLI prints its message and exits 2 without a traceback."""


class LerojdError(Exception):
    """Bad input (file, line or config key named in the message) or an impossible request."""


class DataError(LerojdError):
    """A data file on disk is missing, truncated or malformed."""


class ConfigError(LerojdError):
    """A configuration value is unknown or out of range."""
