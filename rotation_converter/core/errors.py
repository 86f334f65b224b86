"""The one exception type of the conversion core."""


class ConversionError(ValueError):
    """Input that is not a valid rotation, shape or convention; the message names the value."""
