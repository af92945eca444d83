"""The Drake venv of the benchmark scripts: created on first use at
${GCS_DRAKE_VENV:-~/.cache/gcs-planner/drake-venv} with `pip install drake==1.51.1` (override with
GCS_DRAKE_PIP_SPEC); a script calls ensure_drake_venv(__file__, argv) to re-execute itself inside it."""
import os
import shutil
import subprocess
import sys

DEFAULT_VENV = os.path.join(os.path.expanduser("~"), ".cache", "gcs-planner", "drake-venv")
DRAKE_PIP_SPEC = os.environ.get("GCS_DRAKE_PIP_SPEC", "drake==1.51.1")


def log(*args):
    print(*args, file=sys.stderr, flush=True)


def venv_dir():
    return os.path.abspath(os.environ.get("GCS_DRAKE_VENV") or DEFAULT_VENV)


def ensure_drake_venv(script, argv):
    """Re-exec inside the Drake venv (creating it if needed) unless pydrake is already importable
    from the venv we are running in."""
    venv = venv_dir()
    py = os.path.join(venv, "bin", "python")
    inside = os.path.realpath(sys.prefix) == os.path.realpath(venv)
    if inside:
        try:
            import pydrake  # noqa: F401
            return
        except ImportError:
            if os.environ.get("GCS_DRAKE_REEXEC") == "2":
                sys.exit(f"pydrake still not importable in {venv} after `pip install {DRAKE_PIP_SPEC}`")
            log(f"[venv] installing {DRAKE_PIP_SPEC} into {venv}")
            subprocess.check_call([sys.executable, "-m", "pip", "install", "-q", DRAKE_PIP_SPEC])
            os.environ["GCS_DRAKE_REEXEC"] = "2"
            os.execv(py, [py, os.path.abspath(script)] + argv)
    if os.environ.get("GCS_DRAKE_REEXEC"):
        sys.exit(f"re-exec into {venv} did not land inside it (sys.prefix={sys.prefix})")
    if not os.path.exists(py):
        log(f"[venv] creating {venv} and installing {DRAKE_PIP_SPEC} (about 15 s, 430 MB)")
        os.makedirs(os.path.dirname(venv), exist_ok=True)
        base = shutil.which("python3") or sys.executable
        subprocess.check_call([base, "-m", "venv", venv])
        subprocess.check_call([py, "-m", "pip", "install", "-q", DRAKE_PIP_SPEC])
    os.environ["GCS_DRAKE_REEXEC"] = "1"
    os.execv(py, [py, os.path.abspath(script)] + argv)
