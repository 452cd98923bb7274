// tube.cmd -- procedures for films that meet a ring of wire of finite thickness (the
// constraint `tube_top`, the torus (sqrt(x^2 + y^2) - ringr)^2 + (z - zring)^2 = tuber^2)
// along a surface Plateau border; read after evolver/film.cmd. The same names as
// spb.cmd's, for the SPB on the wire.
// Usage:
//   fix_spb                 hold every SPB vertex (on the wire) fixed: the film relaxes
//                           with its border on the wire's surface as a wire of zero
//                           thickness of that shape
//   unfix_spb               let the SPB slide freely on the wire's surface (the static
//                           solve, and mesh maintenance, so that short SPB edges merge)

fix_spb := { fix vertex where on_constraint tube_top }

unfix_spb := { unfix vertex where on_constraint tube_top }
