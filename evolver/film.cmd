// film.cmd -- procedures the orchestrator uses on every film datafile made from
// templates/ (they rely only on the parameter zring, present in all of them).
// Usage: read "evolver/film.cmd" after loading the datafile, then call:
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
// Lengths in units of the ring radius R.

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
