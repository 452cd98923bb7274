// check.cmd -- the convergence check's measure of a sweep, in Evolver: read by the
// orchestrator after film.cmd when a run checks its relaxation every step (its vertex
// attributes go into every dump, which costs a snapshot ~15% more; a run that checks
// less often measures its check sweeps from whole exports instead). Usage:
//   check_mark              keep every vertex's position in chk_x, chk_y, chk_z
//   check_moved             print "@MOVED <largest distance of a vertex from its
//                           check_mark position> <mean edge length>" (R)

define vertex attribute chk_x real
define vertex attribute chk_y real
define vertex attribute chk_z real

check_mark := { set vertex chk_x x; set vertex chk_y y; set vertex chk_z z }

check_moved := {
  printf "@MOVED %.17g %.17g\n", sqrt(max(vertex, (x - chk_x)^2 + (y - chk_y)^2 + (z - chk_z)^2)),
    avg(edge, length)
}
