"""The add-on's one error type."""


class UserError(Exception):
    """Bad input or a failed step, with a message for the user (operators report it as an error)."""
