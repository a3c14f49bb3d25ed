"""benchmarks/suite_cpu.py's pytest plugin: each test's CPU, the process's own and its
reaped children's (a module's stack lands on the test that tears it down), and its wall."""

import json
import os
import resource
import time

import pytest


def _cpu_s() -> tuple[float, float]:
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    (own, children), start = _cpu_s(), time.monotonic()
    yield
    (own_after, children_after), wall_s = _cpu_s(), time.monotonic() - start
    line = json.dumps({'nodeid': item.nodeid, 'wall_s': wall_s, 'self_cpu_s': own_after - own,
                       'children_cpu_s': children_after - children}) + '\n'
    with open(os.path.join(os.environ['VSA_SUITE_CPU_DIR'], 'tests.jsonl'), 'a') as out:
        out.write(line)
