// film.cmd -- procedures the orchestrator uses on every film datafile made from
// templates/ (they rely only on the parameter zring, present in all of them). Every
// command the orchestrator sends is one of these, the datafile's own export_film, or a
// vertex move; a run's evolver.log shows the batches exactly as sent.
// Usage: read "evolver/film.cmd" after loading the datafile, then call:
//   relax_hessian           one Newton sweep (hessian) with the fixed vertices held;
//                           Evolver warns (WARNING 1825) when the Hessian is not
//                           positive definite
//   relax_seek              one hessian_seek sweep (Newton with a line search that never
//                           raises the area: the first sweeps after a cut)
//   relax_g(n)              n gradient-descent iterations (g n; conjugate gradient when
//                           conj_grad is on)
//   lowest_eigenvalue       the lowest eigenvalue of the area Hessian for normal motions,
//                           with the linear metric (approximating the smooth Jacobi
//                           operator's, 1/R^2); prints "@EIG <value>"
//   stretch_film(f)         scale z of every vertex and of the rings by f (zring *= f);
//                           ring vertices follow their boundary parametrisation
//   remesh_edges(emin,emax,q,enear,ynear)
//                           refine edges longer than emax, and edges longer than
//                           enear that come below y = ynear (near the plate, so near
//                           the SPB); then delete edges shorter than emin or shorter
//                           than q times the longest edge of their facets (needles);
//                           edges between two fixed vertices are kept. Prints
//                           "@EDGES <added> <removed>" (vertex counts)
//   smooth_film(a)          equiangulate, then vertex-average the free vertices once
//                           if a = 1; prints "@SMOOTH <swapped> <averaged>"
//   mv(id, x, y, z)         move vertex id to (x, y, z)
//   mvxz(id, x, z)          set x and z of vertex id (an SPB vertex stays on the plate)
//   export_positions        redirected to a file (export_positions >>> "path"): the
//                           vertex count, then x y z p1 of every vertex in Evolver's order
//                           (p1: a ring vertex's ring angle),
//                           as native binary doubles. Between two changes of the mesh's
//                           topology (refine, delete, equiangulate, fix/unfix) the order
//                           is the datafile export_film's, so the orchestrator reads the
//                           rest of the mesh from the last export_film
//   export_near             redirected to a file (export_near >>> "path"): the count,
//                           then x y z p1 of the vertices listed in the integer array
//                           near_ids (near_count of them, set by the orchestrator from
//                           a whole export), as native binary doubles: the per-step
//                           export, sized by the SPB and its neighbourhood
//   export_edges            redirected to a file (export_edges >>> "path"): the edge
//                           count, then the tail and head vertex ids of every edge, in
//                           Evolver's order (a checkpoint writes its edges in that order,
//                           so that the restarted Evolver sums its sweeps as this one)
//   save_film               keep every vertex's position (x, y, z, and p1 on a ring) in
//                           the vertex attributes snap_x, snap_y, snap_z, snap_p: the
//                           snapshot a step starts from (cheap: about 0.05 us a vertex)
//   restore_film            put every vertex back where save_film found it (valid
//                           while the topology is unchanged: no refine, no delete)
// Films with a plate also read evolver/spb.cmd (fix_spb, unfix_spb); a run that checks
// its relaxation every step, evolver/check.cmd (check_mark, check_moved).
// Lengths in units of the ring radius R.

relax_hessian := { quiet on; hessian; quiet off }

relax_seek := { quiet on; hessian_seek; quiet off }

procedure relax_g(integer nsteps) {
  quiet on;
  g nsteps;
  quiet off
}

lowest_eigenvalue := {
  linear_metric on;
  quiet on;
  ritz(-1, 2);
  quiet off;
  linear_metric off;
  printf "@EIG %.17g\n", last_eigenvalue
}

procedure stretch_film(real fac) {
  set vertex z z*fac;
  zring := zring*fac;
  recalc
}

procedure remesh_edges(real emin, real emax, real needle, real enear, real ynear) {
  local nv0;
  local nv1;
  nv0 := vertex_count;
  refine edge where length > emax;
  refine edge ee where ee.length > enear and min(ee.vertex, y) < ynear;
  nv1 := vertex_count;
  delete edge where length < emin;
  delete edge ee where ee.length < needle*max(ee.facet ff, max(ff.edge, length));
  printf "@EDGES %d %d\n", nv1 - nv0, nv1 - vertex_count
}

procedure smooth_film(integer averaging) {
  local nswap;
  local nfree;
  u;
  nswap := equi_count;
  nfree := 0;
  if averaging then {
    nfree := sum(vertex where not fixed, 1);
    V
  };
  printf "@SMOOTH %d %d\n", nswap, nfree
}

procedure mv(integer vid, real px, real py, real pz) {
  vertex[vid].x := px;
  vertex[vid].y := py;
  vertex[vid].z := pz
}

procedure mvxz(integer vid, real px, real pz) {
  vertex[vid].x := px;
  vertex[vid].z := pz
}

export_positions := {
  binary_printf "%lf", vertex_count;
  foreach vertex vv do binary_printf "%lf%lf%lf%lf", vv.x, vv.y, vv.z, vv.p1
}

near_count := 0
define near_ids integer[1]

export_near := {
  binary_printf "%lf", near_count;
  for (near_k := 1; near_k <= near_count; near_k += 1)
    binary_printf "%lf%lf%lf%lf", vertex[near_ids[near_k]].x, vertex[near_ids[near_k]].y,
      vertex[near_ids[near_k]].z, vertex[near_ids[near_k]].p1
}

export_edges := {
  binary_printf "%lf", edge_count;
  foreach edge ee do binary_printf "%lf%lf", ee.vertex[1].id, ee.vertex[2].id
}

define vertex attribute snap_x real
define vertex attribute snap_y real
define vertex attribute snap_z real
define vertex attribute snap_p real

save_film := {
  set vertex snap_x x;
  set vertex snap_y y;
  set vertex snap_z z;
  set vertex snap_p p1
}

// (a ring vertex's coordinates follow its parameter p1 at recalc)
restore_film := {
  set vertex x snap_x;
  set vertex y snap_y;
  set vertex z snap_z;
  for (snap_ring := 1; snap_ring <= high_boundary; snap_ring += 1)
    set vertex p1 snap_p where on_boundary snap_ring;
  recalc
}
