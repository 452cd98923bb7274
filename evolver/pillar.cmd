// pillar.cmd -- procedures for films that meet a pillar (constraint `pillar`, the
// cylinder x^2 + (z - pillarz)^2 = pillarr^2 standing on the plate, its axis along y)
// along a surface Plateau border; read after evolver/film.cmd by a film that declares
// the pillar (templates/hele_shaw.fe.j2, whose PARAMETERs pillarr, pillarz it names).
// Usage:
//   fix_pillar              hold every SPB vertex on the pillar fixed (each time step)
//   unfix_pillar            let the pillar's SPB slide freely on it (mesh maintenance)
//   hold_outside_pillar     put every vertex, edge and facet off the pillar on the
//                           one-sided constraint outside_pillar (the film may touch the
//                           pillar but not enter it); edges and facets carry it so that
//                           refinement and vertex averaging keep it. At load, and again
//                           after every remesh
//   release_pillar          before a Newton sweep, lift the vertices touching the pillar
//                           a hair (1e-9 h) off it, radially (as release_plate does on
//                           the plate: hessian would hold a vertex resting on a one-sided
//                           constraint with only its motion along the surface)

fix_pillar := { fix vertex where on_constraint pillar }

unfix_pillar := { unfix vertex where on_constraint pillar }

hold_outside_pillar := {
  set vertex constraint outside_pillar where not on_constraint pillar;
  set edge constraint outside_pillar where not on_constraint pillar;
  set facet constraint outside_pillar;
  unset vertex constraint outside_pillar where on_constraint pillar and on_constraint outside_pillar
}

release_pillar := {
  local fac;
  foreach vertex vv where on_constraint outside_pillar and
      vv.x^2 + (vv.z - pillarz)^2 < (pillarr + 1e-10)^2 do {
    fac := (pillarr + 1e-9)/sqrt(vv.x^2 + (vv.z - pillarz)^2);
    vv.x := vv.x*fac;
    vv.z := pillarz + (vv.z - pillarz)*fac
  }
}
