"""The run-directory format of the static films on wires of finite thickness: the film
between two tubes and the Möbius film on its tube (the files are named in
:mod:`analysis.kernel.runformat`, whose :class:`~analysis.kernel.runformat.Column` this
uses). Lengths in ``R``.
"""

from __future__ import annotations

from analysis.kernel.runformat import Column

#: Keys a static film between rings of wire of finite thickness (``[rings] tube_radius``)
#: adds to the static catenoid's ``summary.json`` (which has ``neck_radius``,
#: ``area_norm`` over 2 pi R^2, ``lowest_eigenvalue``, ``exact_neck_radius``,
#: ``exact_area_norm``, ``cos_psi_min``, ``cos_psi_max`` as without tubes).
TUBE_SUMMARY_KEYS: dict[str, str] = {
    "tube_radius": "w, the rings' wire radius (R)",
    "half_separation": "d, the tube centres at z = +-d (R)",
    "exact_d_critical": "the fold d_c(w) of the exact free film's family (R)",
    "exact_lowest_eigenvalue": "the exact free film's lowest eigenvalue of the second "
                               "variation with the wire's curvature term (1/R^2)",
}

#: Keys of a Möbius film's ``summary.json`` (``geometry.kind = "mobius"``).
MOBIUS_SUMMARY_KEYS: dict[str, str] = {
    "half_width": "b, the band's half-width (R)", "half_twists": "k, its half-twists",
    "tube_radius": "w, the radius of the tube around the boundary (R; 0: the wire itself)",
    "spb": '"free" (slid on the tube to Psi = pi/2) or "held" (where the start put it)',
    "area": "area of the whole film (R^2)",
    "cos_psi_max": "largest |cos Psi| along the SPB (null on a wire)",
    "spb_angle_min": "smallest angle v of the SPB around the tube (pi: facing the band)",
    "spb_angle_max": "largest", "spb_gap_max": "largest distance of an SPB vertex off the tube",
    "lowest_eigenvalue": "the lowest eigenvalue of the area Hessian with the SPB as solved "
                         "(free or held), reduced basis, linear metric (1/R^2)",
    "eigenvalues_free": "the lowest eigenvalues with the SPB free on the tube (tube, free)",
    "eigenvalues_held": "the lowest eigenvalues of the same film with the SPB held",
    "evolver_eigenvalue_held": "Evolver's own (ritz, normal lines) with the SPB held",
    "axis_crossing": "where the film crosses the negative x axis, as a distance from the "
                     "axis (R): the band's middle at u = pi, where the film forms its neck",
    "mode_peak": "where the lowest mode's amplitude is largest, [x, y, z] (R)",
    "converged": "the interior relaxed to relax.tolerance and a free SPB to cos_tolerance",
    "relax_residual": "the last sweep's largest vertex move (mean edges)",
    "spb_newton_steps": "the free SPB's Newton steps", "vertices": "of the mesh",
    "facets": "of the mesh", "sweeps": "Newton sweeps of the interior",
    "evolver_cpu_s": "CPU seconds of Evolver", "wall_s": "wall seconds",
}
MOBIUS_SPB_COLUMNS: tuple[Column, ...] = (
    Column("U", "", "the SPB vertex's nearest point's parameter on the curve, in [0, 4 pi)"),
    Column("v", "", "its angle around the tube (pi: the side facing the band)"),
    Column("x", "R", "SPB vertex, lab frame (the band's axis: z)"),
    Column("y", "R", "SPB vertex"),
    Column("z", "R", "SPB vertex"),
    Column("cos_psi", "", "cos of the contact angle (its sign a convention of the loop's "
                          "direction on a one-sided film)"),
)
