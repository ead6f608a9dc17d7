"""What the MPI tests share: the launcher's command line and the comparison without the
wall-clock fields."""
import os

MPIRUN = os.environ.get("MPIRUN", "mpirun")

# A simulation result's wall-clock fields: they differ between any two runs.
RESULT_TIMING = frozenset({"wall_s", "setup_s", "sub_sphere_steps_per_s"})


def mpirun_prefix(n, *extra):
    """mpirun on loopback with n ranks (as root it must be allowed explicitly)."""
    root = ["--allow-run-as-root"] if os.geteuid() == 0 else []
    return [MPIRUN, *root, "--oversubscribe", "--mca", "btl", "self,vader,tcp", *extra, "-np", str(n)]


def without(doc, keys):
    """doc with every entry named in keys removed, at any depth."""
    if isinstance(doc, dict):
        return {k: without(v, keys) for k, v in doc.items() if k not in keys}
    if isinstance(doc, list):
        return [without(v, keys) for v in doc]
    return doc
