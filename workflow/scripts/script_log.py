"""Send a workflow script's stderr (warnings and any traceback) to its rule's log file.

The last line of a successful job's log is ``compute <s> s``: the wall time spent inside
``logged`` (after the script's imports), which ``benchmarks/bench_pipeline.py`` adds up.
"""

import json
import sys
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def logged(path: str) -> Iterator[None]:
    """Redirect ``sys.stderr`` to ``path``; a failure's traceback is written there too."""
    with open(path, "w") as log:
        saved, sys.stderr = sys.stderr, log
        start = time.perf_counter()
        try:
            yield
        except BaseException:
            traceback.print_exc(file=log)
            raise
        else:
            print(f"compute {time.perf_counter() - start:.3f} s", file=log)
        finally:
            sys.stderr = saved


def json_inputs(paths: list[str]) -> list:
    """The JSON document of each input file, in order."""
    documents = []
    for path in paths:
        with open(path) as f:
            documents.append(json.load(f))
    return documents
