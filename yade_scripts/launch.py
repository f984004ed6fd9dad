"""Start YADE as a Python module and run one rockdyn script: no remote prompt, no XML-RPC server.

Run from the run directory (command.txt holds the exact line):

    OMP_NUM_THREADS=1 python3 launch.py /usr/bin/yade -j 1 run.py

Why not `yade -n -x run.py`: YADE's launcher, run as a program, opens a TCP Python prompt
(0.0.0.0:9000+) and an XML-RPC server (0.0.0.0:21000+) in every run, guarded only by a six-letter
secret it prints to the log. Imported as a module (YADE's documented use from other Python programs, `from
yadeimport import *` with yadeimport.py a link to the yade executable) the same launcher sets YADE up
and starts neither server. This file does that import without the link, then runs the script as
`__main__`, as `yade -x` does: an uncaught exception prints its traceback and exits 1.
"""
import atexit
import importlib.machinery
import importlib.util
import os
import shutil
import sys


TMP_NOTE = ".yade-tmp"        # in the run directory: the path of YADE's temporary directory


def _remove(tmp, note):
    shutil.rmtree(tmp, True)
    if os.path.exists(note):
        os.remove(note)


def main(argv):
    if len(argv) < 4 or argv[1] != "-j" or not argv[2].isdigit():
        sys.exit("usage: python3 launch.py YADE_EXECUTABLE -j THREADS SCRIPT.py [SCRIPT ARGUMENTS]")
    exe, threads, script = argv[0], argv[2], argv[3]
    os.environ["OMP_NUM_THREADS"] = threads
    sys.argv = [exe, "-n", "-j", threads]           # what YADE's launcher parses while it is imported
    loader = importlib.machinery.SourceFileLoader("yadeimport", exe)
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader("yadeimport", loader))
    sys.modules["yadeimport"] = module
    loader.exec_module(module)
    if "yade.remote" in sys.modules:                 # a launcher that serves even when imported: refuse to run
        sys.exit("launch.py: this YADE started its remote servers while imported; refusing to run")
    # YADE's temporary directory (/tmp/yade-XXXXXX, whatever $TMPDIR says), which its launcher removes only when run
    # as a program: removed at exit, and named in TMP_NOTE for rockdyn to remove after a run it had to kill
    tmp = os.path.dirname(sys.modules["yade"].Omega().tmpFilename())
    with open(TMP_NOTE, "w") as fh:
        fh.write(tmp)
    atexit.register(_remove, tmp, os.path.abspath(TMP_NOTE))
    sys.argv = argv[3:]
    sys.path.insert(0, os.getcwd())
    scope = sys.modules["__main__"].__dict__        # as `yade -x`: the script runs in __main__, where YADE puts
    scope["__file__"] = os.path.abspath(script)     # labelled engines (its __builtins__ is the builtins module)
    with open(script) as fh:
        code = compile(fh.read(), script, "exec")
    exec(code, scope)


if __name__ == "__main__":
    main(sys.argv[1:])
