"""The friction law of a calibrated material, asked of shearzone itself:
`shearzone calibrate --evaluate TABLE --mu M --inertial-number I` is the
one reader of the calibration table (mu_eff.csv), so that a study's
prediction uses exactly the law a continuum run uses (the form the table
adopted for the material: power law or mu(I)).

The executable is $SHEARZONE, else build/bin/shearzone of the repository.
Used by results/calibration/summarise.py.
"""
import csv
import io
import os
import subprocess

_HERE = os.path.dirname(os.path.abspath(__file__))


def shearzone():
    """The shearzone executable."""
    return os.environ.get("SHEARZONE") or os.path.join(
        _HERE, os.pardir, "build", "bin", "shearzone")


def evaluate(table, mu, inertial_numbers):
    """[(mu_eff, standard_error)] of the table's material of microscopic
    friction mu at each inertial number (0: the quasi-static limit).
    Raises RuntimeError with shearzone's message if it refuses."""
    p = subprocess.run(
        [shearzone(), "calibrate", "--evaluate", table, "--mu", repr(mu),
         "--inertial-number", ",".join(repr(float(i))
                                       for i in inertial_numbers)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise RuntimeError(p.stderr.strip())
    rows = csv.DictReader(io.StringIO(
        "".join(l + "\n" for l in p.stdout.splitlines()
                if not l.startswith("#"))))
    return [(float(r["mu_eff"]), float(r["standard_error"])) for r in rows]


def friction_law(table, mu):
    """mu_eff(I) of the material of microscopic friction mu in the table
    file, or None if the table has no such material (or no table)."""
    if not table or not os.path.exists(table):
        return None
    try:
        evaluate(table, mu, [0.])
    except RuntimeError:
        return None
    return lambda i: evaluate(table, mu, [i])[0][0]
