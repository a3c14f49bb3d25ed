"""Build the interface packages in this folder into wheels for the venv that runs this script.

control_msgs and tf2_msgs have no wheels on PyPI; the rosidl tool chain does. Each package is
configured with CMake against the venv (its prefix), built, installed into a staging folder,
and packed as a wheel that pip installs into the venv's root: libraries in `lib/`, the Python
package in site-packages, the ament index and CMake files in `share/`. pip then owns, and can
uninstall, every file.

    python interfaces/build_wheels.py OUT_DIR      (make calls it; see the Makefile)

Needs cmake and a C/C++ compiler (Debian: `apt-get install cmake g++`) and the pinned build
tools of interfaces/requirements.txt in the venv.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import os
from pathlib import Path
import shutil
import subprocess
import sys
import sysconfig
import time
import xml.etree.ElementTree as ElementTree

HERE = Path(__file__).resolve().parent
PACKAGES = ('tf2_msgs', 'control_msgs')
#: A local version label: these wheels are built here, not the upstream ones.
LOCAL_LABEL = 'vsaros'


def _tool(name: str) -> str:
    path = shutil.which(name)
    if path is None:
        sys.exit(f'build_wheels: {name!r} not found: the interface packages need cmake and a '
                 f'C/C++ compiler (Debian: apt-get install cmake g++)')
    return path


def _run(command: list[str], log: Path, env: dict[str, str]) -> None:
    with log.open('a') as out:
        out.write(f'$ {" ".join(command)}\n')
        out.flush()
        done = subprocess.run(command, stdout=out, stderr=subprocess.STDOUT, env=env)
    if done.returncode != 0:
        tail = ''.join(log.read_text().splitlines(keepends=True)[-30:])
        sys.exit(f'build_wheels: {command[0]} failed ({done.returncode}); the end of {log}:\n'
                 f'{tail}')


def _version(package: Path) -> str:
    return ElementTree.parse(package / 'package.xml').getroot().findtext('version').strip()


def _dependencies(package: Path) -> list[str]:
    root = ElementTree.parse(package / 'package.xml').getroot()
    return sorted({d.text.strip() for d in root.iter('depend')})


def _build(name: str, work: Path, env: dict[str, str]) -> Path:
    """Configure, build and stage one package; returns the staged prefix."""
    prefix = Path(sys.prefix)
    source, build, stage = HERE / name, work / 'build' / name, work / 'stage' / name
    shutil.rmtree(stage, ignore_errors=True)
    shutil.rmtree(build, ignore_errors=True)        # pins changed: nothing cached from before
    build.mkdir(parents=True, exist_ok=True)
    log = work / f'{name}.log'
    log.write_text('')
    _run([_tool('cmake'), '-S', str(source), '-B', str(build),
          f'-DCMAKE_INSTALL_PREFIX={prefix}', f'-DCMAKE_PREFIX_PATH={prefix}',
          '-DBUILD_TESTING=OFF', '-DCMAKE_BUILD_TYPE=Release',
          f'-DPython3_EXECUTABLE={sys.executable}',
          f'-DCMAKE_PROJECT_INCLUDE={HERE / "drop_missing_include_dirs.cmake"}'], log, env)
    _run([_tool('cmake'), '--build', str(build), f'-j{os.cpu_count() or 1}'], log, env)
    _run([_tool('cmake'), '--install', str(build)], log, {**env, 'DESTDIR': str(stage)})
    return stage / prefix.relative_to(prefix.anchor)


def _metadata(name: str, version: str, requires: list[str]) -> str:
    lines = ['Metadata-Version: 2.1', f'Name: ros-{name.replace("_", "-")}',
             f'Version: {version}',
             f'Summary: {name} interfaces (a subset, wire-identical), built by vsa_ros',
             'License: BSD-3-Clause']
    lines += [f'Requires-Dist: ros-{r.replace("_", "-")}' for r in requires]
    return '\n'.join(lines) + '\n'


def _pack(name: str, staged: Path, out: Path) -> Path:
    """A wheel of the staged files: site-packages as its root, the rest as prefix data."""
    version = f'{_version(HERE / name)}+{LOCAL_LABEL}'
    dist = f'ros_{name}-{version}'
    tree = out / 'tree' / dist
    shutil.rmtree(tree, ignore_errors=True)
    site = staged / Path(sysconfig.get_path('purelib')).relative_to(sys.prefix)
    for item in site.iterdir():
        if not item.name.endswith('.egg-info'):   # the wheel's dist-info takes its place
            shutil.copytree(item, tree / item.name)
    data = tree / f'{dist}.data' / 'data'
    for item in staged.iterdir():
        if item.name != 'lib':
            shutil.copytree(item, data / item.name)
    for item in (staged / 'lib').iterdir():
        if item.name != site.relative_to(staged / 'lib').parts[0]:
            target = data / 'lib' / item.name
            target.parent.mkdir(parents=True, exist_ok=True)
            (shutil.copytree if item.is_dir() else shutil.copy2)(item, target)
    info = tree / f'{dist}.dist-info'
    info.mkdir()
    (info / 'METADATA').write_text(_metadata(name, version, _dependencies(HERE / name)))
    tag = (f'cp{sys.version_info.major}{sys.version_info.minor}-'
           f'cp{sys.version_info.major}{sys.version_info.minor}-'
           f'{sysconfig.get_platform().replace("-", "_").replace(".", "_")}')
    (info / 'WHEEL').write_text(f'Wheel-Version: 1.0\nGenerator: vsa_ros build_wheels\n'
                                f'Root-Is-Purelib: false\nTag: {tag}\n')
    subprocess.run([sys.executable, '-m', 'wheel', 'pack', str(tree), '-d', str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    shutil.rmtree(tree)
    return next(out.glob(f'{dist}-*.whl'))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('out', type=Path, help='folder for the wheels (and the build)')
    args = parser.parse_args(argv)
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob('*.whl'):
        old.unlink()
    # The venv's tools (ament, rosidl) first on PATH, as `source setup.bash` would put them.
    env = {**os.environ, 'PATH': f'{Path(sys.executable).parent}{os.pathsep}'
           f'{os.environ.get("PATH", "")}', 'AMENT_PREFIX_PATH': sys.prefix}
    # The packages do not depend on each other: built side by side, the one-threaded
    # steps of each (CMake's configure, the rosidl generators) overlap on the cores.
    with concurrent.futures.ThreadPoolExecutor(len(PACKAGES)) as pool:
        for name, (wheel, seconds) in zip(PACKAGES, pool.map(
                lambda name: _build_and_pack(name, out, env), PACKAGES), strict=True):
            print(f'build_wheels: {wheel.name} in {seconds:.0f} s')
    return 0


def _build_and_pack(name: str, out: Path, env: dict[str, str]) -> tuple[Path, float]:
    start = time.monotonic()
    return _pack(name, _build(name, out, env), out), time.monotonic() - start


if __name__ == '__main__':
    sys.exit(main())
