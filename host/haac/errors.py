"""The host tools' error types: each becomes one line on stderr and an exit code."""


class HaacError(Exception):
    """A failure the user can act on; printed as one line, exit status 1."""

    exit_code = 1


class UsageError(HaacError):
    """Bad arguments or bad input data (file, line): exit status 2."""

    exit_code = 2


class InputError(UsageError):
    """An input file that cannot be used; the message names file and line."""

    def __init__(self, path, message, line=None):
        where = f"{path}:{line}" if line is not None else f"{path}"
        super().__init__(f"{where}: {message}")
        self.path = path
        self.line = line
