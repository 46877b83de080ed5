"""The one error type of the RCSSServerMJ protocol layer."""


class ProtocolError(ValueError):
    """A malformed or unexpected message; the text is one line naming what was wrong."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))
