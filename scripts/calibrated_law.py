"""The friction law of a calibrated material from a `shearzone calibrate`
table (mu_eff.csv): the form its row names (`mu_eff_form`), as a function
of the inertial number. Shared by results/calibration/summarise.py and
results/dem-refraction/run.py."""


def friction_law(table, mu):
    """table: the rows of mu_eff.csv (csv.DictReader); mu: the microscopic
    friction. Returns mu_eff(I), or None if the table has no such row."""
    for row in table:
        if abs(float(row["mu"]) - mu) < 1e-9:
            if row["mu_eff_form"] == "power law":
                m0, a, b = (float(row[k]) for k in
                            ("power_mu_0", "power_a", "power_b"))
                return lambda i: m0 + a * i ** b
            ms, m2, i0 = (float(row[k]) for k in ("mu_s", "mu_2", "I_0"))
            return lambda i: ms + (m2 - ms) * i / (i0 + i)
    return None
