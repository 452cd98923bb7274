// curve_tube.cmd -- procedures for films whose surface Plateau border lies on a tube
// around a closed space curve: the datafile's two-parameter boundary `tube` (p1 along
// the curve, p2 around it); read after evolver/film.cmd. The same names as spb.cmd's.
// A vertex on a two-parameter boundary also slides along the SPB, a motion of the mesh
// that the discrete area barely resists: the orchestrator keeps the SPB fixed while the
// film relaxes and moves a free SPB itself (boundary parameters, set vertex[i] p1/p2).
// Usage:
//   fix_spb                 hold every SPB vertex (on the tube) fixed
//   unfix_spb               let the SPB vertices slide on the tube

fix_spb := { fix vertex where on_boundary tube }

unfix_spb := { unfix vertex where on_boundary tube }
