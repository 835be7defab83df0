"""Messages the library leaves to the command line: silent unless a caller asks for them.

``compile_notice`` is called once per process with a line saying that numba is
compiling (not loading from its cache); the command line sets it to its stderr
writer, a library user may set it to ``print``. Kept free of imports, so setting it
costs nothing for commands that never compile.
"""

from __future__ import annotations

from collections.abc import Callable

compile_notice: Callable[[str], None] | None = None
"""Where the "compiling ... (once, cached)" line goes; None: nowhere (the default)."""
