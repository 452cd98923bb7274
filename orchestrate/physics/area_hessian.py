"""The Hessian of a triangulated film's area in a reduced basis, with walls: Python's own,
for films whose boundary Evolver cannot restrict to its physical motion (an SPB on a
two-parameter boundary, the tube around a curve), and for one-sided films.

Per triangle ``(a, b, c)`` with ``N = (b - a) x (c - a)``, ``A = |N|/2``; ``dN = J dx`` with
``J_a = [c - b]_x``, ``J_b = -[c - a]_x``, ``J_c = [b - a]_x`` (``[v]_x w = v x w``), and
``d^2 N[d, d'] = (d_b - d_a) x (d'_c - d'_a) + (d'_b - d'_a) x (d_c - d_a)``, so::

    d^2 A = (J d)^T (I - n n^T) (J d') / (2 |N|) + (1/2) n . d^2 N[d, d']

(``n = N/|N|``). Each vertex ``i`` gets basis vectors ``u_i`` (one per degree of freedom):

* a free vertex: the normal *line* of the film at it, the principal direction of
  ``sum_f A_f n_f n_f^T`` over its facets (Evolver's ``hessian_normal_one``): no sign,
  so a one-sided film, which has no consistent normal vector, has one; the sign of
  each vertex's basis vector is a gauge (a diagonal +-1 similarity) that leaves the
  eigenvalues unchanged. Tangential motions are left out: in full coordinates the
  discrete area is not bounded below along them (vertices gathering to flatten the
  polyhedron), which fills the spectrum with negative mesh modes;
* a vertex on a mirror plane: that line projected into the mirror;
* a free SPB vertex on a wall: the SPB's in-wall normal ``N`` (in the wall's tangent
  plane, perpendicular to the SPB), moved along the wall's geodesic,
  ``x(e) = x + e N - (e^2/2) II(N, N) n_w``, which adds ``II(N, N) (F . n_w)`` to its
  diagonal (``F = -grad A``; ``II`` the wall's second fundamental form for its outward
  normal ``n_w``, from the wall's normal field by central differences): the wall's
  curvature term of the second variation (``+(1/w) oint f^2`` on a tube);
* a fixed vertex (a held SPB, a wire): none.

The metric is Evolver's ``linear_metric``: the displacement interpolated linearly over
each facet, ``M_ij = A_f (1 + delta_ij)/12 (u_i . u_j)``. Eigenvalues then approximate
the Jacobi operator's in ``1/R^2``. Lengths in ``R``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh, spsolve

from orchestrate.physics.contact import area_gradient
from orchestrate.physics.mesh import MIRROR_NORMALS, Mesh


def _skew(v: np.ndarray) -> np.ndarray:
    """``[v]_x`` for each row of ``v``: (k, 3, 3)."""
    z = np.zeros(len(v))
    return np.stack([np.stack([z, -v[:, 2], v[:, 1]], 1), np.stack([v[:, 2], z, -v[:, 0]], 1),
                     np.stack([-v[:, 1], v[:, 0], z], 1)], 1)


def triangle_hessians(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The 9x9 Hessian of each facet's area in its corners' coordinates (a, b, c order):
    (F, 9, 9)."""
    a, b, c = (points[faces[:, k]] for k in range(3))
    big_n = np.cross(b - a, c - a)
    norm = np.linalg.norm(big_n, axis=1)
    n = big_n / norm[:, None]
    jac = np.concatenate([_skew(c - b), -_skew(c - a), _skew(b - a)], axis=2)  # (F, 3, 9)
    proj = np.eye(3)[None] - n[:, :, None] * n[:, None, :]
    first = np.einsum("fki,fkl,flj->fij", jac, proj, jac) / (2 * norm)[:, None, None]
    # n . (u x v) = u^T K v with K = -[n]_x; u = d_b - d_a, v = d'_c - d'_a and the swap
    k = -_skew(n)
    sel_b = np.zeros((3, 9))
    sel_c = np.zeros((3, 9))
    sel_b[:, 3:6], sel_b[:, 0:3] = np.eye(3), -np.eye(3)
    sel_c[:, 6:9], sel_c[:, 0:3] = np.eye(3), -np.eye(3)
    second = np.einsum("ki,fkl,lj->fij", sel_b, k, sel_c)
    second = second + np.transpose(second, (0, 2, 1))
    return first + 0.5 * second


def normal_lines(mesh: Mesh) -> np.ndarray:
    """The film's normal line at each vertex (unit, sign arbitrary), (N, 3)."""
    p, f = mesh.points, mesh.faces
    big_n = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    area = 0.5 * np.linalg.norm(big_n, axis=1)
    n = big_n / (2 * area)[:, None]
    outer = area[:, None, None] * n[:, :, None] * n[:, None, :]
    acc = np.zeros((len(p), 3, 3))
    for k in range(3):
        np.add.at(acc, f[:, k], outer)
    return np.linalg.eigh(acc)[1][:, :, -1]


@dataclass
class WallVertices:
    """Free SPB vertices on one wall: mesh indices, their in-wall normals ``N`` (unit)."""

    wall: object
    index: np.ndarray
    normal: np.ndarray


@dataclass
class ReducedHessian:
    """``H`` and ``M`` in the reduced basis; ``owner[k]`` is the vertex of dof ``k`` and
    ``basis[k]`` its unit vector; ``gradient`` the area's gradient in the basis."""

    hessian: sp.csr_matrix
    mass: sp.csr_matrix
    owner: np.ndarray
    basis: np.ndarray
    gradient: np.ndarray

    def lowest(self, k: int = 3, shift: float = -50.0) -> np.ndarray:
        """The ``k`` lowest eigenvalues (1/R^2), by shift-invert below them."""
        return self.lowest_modes(k, shift)[0]

    def lowest_modes(self, k: int = 3, shift: float = -50.0) -> tuple[np.ndarray, np.ndarray]:
        """The ``k`` lowest eigenvalues (1/R^2), ascending, and their eigenvectors (one
        column per value, a displacement per degree of freedom along ``basis``)."""
        k = min(k, self.hessian.shape[0] - 1)
        vals, vecs = eigsh(self.hessian.tocsc(), k=k, M=self.mass.tocsc(), sigma=shift,
                           which="LM")
        order = np.argsort(vals)
        return vals[order], vecs[:, order]

    def newton_step(self, only: np.ndarray | None = None) -> np.ndarray:
        """``-H^-1 g``: the Newton step of every degree of freedom (R). ``only``: mask of
        the dofs whose gradient drives the step (the others' is taken as zero: an
        interior that another solver has relaxed, whose residual in this basis is that
        solver's normal against this one's), which makes the step that of the Schur
        complement on those dofs."""
        g = self.gradient if only is None else np.where(only, self.gradient, 0.0)
        return spsolve(self.hessian.tocsc(), -g)


def wall_curvature(wall, points: np.ndarray, directions: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """``II(X, X) = X . D_X n_w`` of the wall along unit tangent ``directions`` (1/R)."""
    dn = (wall.normal(points + h * directions) - wall.normal(points - h * directions)) / (2 * h)
    return np.einsum("ij,ij->i", directions, dn)


def reduced_hessian(mesh: Mesh, walls: list[WallVertices], fixed: np.ndarray) -> ReducedHessian:
    """The area Hessian of ``mesh`` in the basis of the module docstring: the free SPB
    vertices ``walls`` along their in-wall normals (with the wall's curvature term),
    ``fixed`` vertices (a held SPB, a wire) frozen, every other vertex along its normal
    line (projected into the mirror planes it lies on)."""
    n_pts = len(mesh.points)
    basis = normal_lines(mesh)
    for name, m in MIRROR_NORMALS.items():
        on = mesh.on_constraint(name)
        if on.any():
            b = basis[on] - np.outer(basis[on] @ np.array(m), m)
            basis[on] = b / np.linalg.norm(b, axis=1)[:, None]
    active = ~np.asarray(fixed, bool)
    force = -area_gradient(mesh.points, mesh.faces)
    diag_extra = np.zeros(n_pts)
    for wv in walls:
        basis[wv.index] = wv.normal
        n_w = wv.wall.normal(mesh.points[wv.index])
        ii = wall_curvature(wv.wall, mesh.points[wv.index], wv.normal)
        diag_extra[wv.index] = ii * np.einsum("ij,ij->i", force[wv.index], n_w)
        active[wv.index] = True
    dof = np.full(n_pts, -1)
    owner = np.flatnonzero(active)
    dof[owner] = np.arange(len(owner))
    f = mesh.faces
    tri = triangle_hessians(mesh.points, f)  # (F, 9, 9)
    # project each 3x3 block (corner r, corner s) on the corners' basis vectors
    u = basis[f]  # (F, 3, 3): corner, xyz
    blocks = tri.reshape(len(f), 3, 3, 3, 3)  # f, r, i, s, j
    h_rs = np.einsum("fri,frisj,fsj->frs", u, blocks, u)
    area = mesh.facet_areas()
    m_rs = area[:, None, None] * (np.ones((3, 3)) + np.eye(3))[None] / 12 \
        * np.einsum("fri,fsi->frs", u, u)
    rows = dof[f][:, :, None].repeat(3, 2)
    cols = dof[f][:, None, :].repeat(3, 1)
    keep = (rows >= 0) & (cols >= 0)
    size = len(owner)
    hess = sp.coo_matrix((h_rs[keep], (rows[keep], cols[keep])), shape=(size, size)).tocsr()
    hess = hess + sp.diags(diag_extra[owner])
    mass = sp.coo_matrix((m_rs[keep], (rows[keep], cols[keep])), shape=(size, size)).tocsr()
    gradient = -np.einsum("ij,ij->i", force[owner], basis[owner])
    return ReducedHessian(hess, mass, owner, basis[owner], gradient)
