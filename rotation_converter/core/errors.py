"""The one exception type of the conversion core."""

__all__ = ['ConversionError']


class ConversionError(ValueError):
    """Input that is not a valid rotation, shape or convention; the message names the value."""
