"""benchmarks/suite_cpu.py's hook in every Python process of the run (on PYTHONPATH only
there): its CPU at exit, appended as one JSON line."""

import atexit
import json
import os
import resource
import sys

_FOLDER = os.environ.get('VSA_SUITE_CPU_DIR')


def _record() -> None:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    line = json.dumps({'argv': sys.argv[:6], 'pid': os.getpid(),
                       'cpu_s': usage.ru_utime + usage.ru_stime}) + '\n'
    try:
        with open(os.path.join(_FOLDER, 'processes.jsonl'), 'a') as out:
            out.write(line)               # (one short write: whole lines from every process)
    except OSError:
        pass


if _FOLDER:
    atexit.register(_record)
