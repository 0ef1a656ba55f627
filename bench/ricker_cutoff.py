"""The default delay of sph-op's Ricker profile, shared by the bench scripts.

a_c solves (2a² + 4a³) e^{−a²} = 1e-12 (a bound on |s|/A + |ds/da|/A), found by
bisection on [3, 40] exactly as src/source/profile_support.rs `ricker_cutoff` does;
the default delay is t0 = a_c/(π f), a_c ≈ 5.87.
"""
import math

NEGLIGIBLE = 1e-12


def ricker_cutoff():
    """a_c with (2a² + 4a³) e^{−a²} = NEGLIGIBLE (≈ 5.87)."""
    lo, hi = 3.0, 40.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (2 * mid * mid + 4 * mid**3) * math.exp(-mid * mid) > NEGLIGIBLE:
            lo = mid
        else:
            hi = mid
    return hi
