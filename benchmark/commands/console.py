"""How the commands print an error: one greppable line, its text never read as markup."""

from __future__ import annotations

from typing import Any

from rich.text import Text


def print_error(console: Any, message: object) -> None:
    """``error: <message>`` on ``console`` (a rich Console): unwrapped, and a ``[`` in the
    message (``Callable[[float], float]``, a list of allowed values) printed as it is."""

    console.print(Text.assemble(("error:", "red"), " ", str(message)), soft_wrap=True,
                  highlight=False)
