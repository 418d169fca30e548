"""The project's input error (here because sim/ never imports app/; app and drivers use it too).

`InputError` marks bad user input (a file, a key, a value): the CLI prints its
message as one line and exits with code 2. Messages name the file, the key and
what is wrong, so the user can fix it without reading a traceback.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input: a file, key or value that cannot be used as given (exit code 2)."""
