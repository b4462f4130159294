"""What the command line reports as a user's error: one line naming what to fix, exit status 2.

:func:`user_error` maps the package's own error types (each raised with a message that names
the setting, file or value and the fix) and the operating system's faults a user can fix (a
full disk, a folder that cannot be written) to that line; anything else is a bug and keeps its
traceback.
"""
from __future__ import annotations

import errno


USER_ERRORS = (("replication.core.config", "ConfigError"), ("replication.core.settings", "SettingsError"),
               ("replication.infants.checks", "InfantDataError"), ("replication.core.io", "DiskFullError"),
               ("replication.study.results", "ResultsError"))


def user_error(exc: BaseException) -> str | None:
    """The one-line message for ``exc`` if it is a user's error, else ``None``."""
    import sys

    # An error of one of these types can only exist if its module was imported: look them up
    # there (importing them here would cost seconds of scipy/matplotlib before a one-line error).
    own = [getattr(sys.modules[m], c) for m, c in USER_ERRORS if m in sys.modules]
    if isinstance(exc, tuple(own)):
        return _one_line(str(exc))
    if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return _one_line(f"no space left on the disk writing {exc.filename or 'a file'}: free some space "
                         "or choose another --out / REPLICATION_CACHE")
    if isinstance(exc, (PermissionError, IsADirectoryError, NotADirectoryError, FileNotFoundError)) \
            and exc.filename:
        return _one_line(f"{exc.filename}: {exc.strerror}; check the path and its permissions")
    return None


def _one_line(text: str) -> str:
    return " ".join(text.split())
