"""Independent reference implementation of the gravity-free SLIP return map.

Written from Ghigliazza, Altendorfer, Holmes & Koditschek, "A Simply Stabilized
Running Model" (SIAM J. Appl. Dyn. Syst. 2003), section 2.1 and Appendix A, with
the project's conventions (README).  ``scipy_map`` is the double-precision reference
(SciPy quadrature); ``mp_sweep`` evaluates the sweep angle (2.10) with mpmath at
30+ digits by a different route (other substitution, other root solve, generic
divided differences); ``selfcheck`` compares the two.
"""
