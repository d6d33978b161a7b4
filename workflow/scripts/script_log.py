"""Send a workflow script's stderr (warnings and any traceback) to its rule's log file."""

import sys
import traceback
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def logged(path: str) -> Iterator[None]:
    """Redirect ``sys.stderr`` to ``path``; a failure's traceback is written there too."""
    with open(path, "w") as log:
        saved, sys.stderr = sys.stderr, log
        try:
            yield
        except BaseException:
            traceback.print_exc(file=log)
            raise
        finally:
            sys.stderr = saved
