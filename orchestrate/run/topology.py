"""What a step needs of the film that depends on its topology alone: its SPB chains on
each of its walls, the facets their contact angles read, which SPB vertices move, and
the junctions (vertices on two walls, where the SPBs of a plate and of a pillar on it
meet). Kept from one whole export of the mesh to the next (a positions-only export
shares the ``faces`` array). Lengths in the scene's unit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from orchestrate.physics.contact import spb_fans
from orchestrate.physics.mesh import Mesh, MirrorPlane
from orchestrate.physics.spb import (SpbChain, junction_cos_psi, junction_velocity,
                                     shared_tangent, spb_chains)
from orchestrate.physics.wall import Wall


@dataclass(frozen=True)
class Junction:
    """A moving SPB vertex on two walls: ``at`` its position among the moving vertices,
    ``walls`` the indices of the two walls, ``neighbours`` the (chain, position) of its
    neighbour along each chain it ends (one or two). It moves along the curve the two
    walls share (:func:`orchestrate.physics.spb.junction_velocity`)."""

    at: int
    walls: tuple[int, int]
    neighbours: tuple[tuple[int, int], ...]


@dataclass
class Topology:
    """The SPB topology of one mesh (module docstring)."""

    faces: np.ndarray  # the key: the faces array of the whole export
    chains: list[SpbChain]  # every wall's, wall after wall
    groups: list[tuple[int, list[int]]]  # (wall index, its chains' indices)
    fans: np.ndarray  # facets touching an SPB vertex (contact angles)
    movable: np.ndarray  # mesh indices of the SPB vertices that move
    where: np.ndarray  # (chain, position in chain) of each
    flat: np.ndarray  # position of each in the chains laid end to end
    spb: np.ndarray  # mesh indices of every SPB vertex, chain after chain
    masks: list[np.ndarray]  # per chain: its movable vertices (a junction: in one chain)
    wall_of: np.ndarray  # per moving vertex: the index of its chain's wall
    junctions: list[Junction]
    step_edges: np.ndarray  # the edges at a movable vertex (the step limit)

    @classmethod
    def of(cls, mesh: Mesh, walls: tuple[Wall, ...],
           moving: Callable[[SpbChain], np.ndarray],
           mirrors: dict[str, MirrorPlane] | None = None) -> "Topology":
        """``walls``: the film's walls (each wall's chains on its constraint);
        ``moving(chain)``: mask over the chain's vertices that the friction law moves;
        ``mirrors``: the film's mirror planes."""
        chains: list[SpbChain] = []
        groups: list[tuple[int, list[int]]] = []
        labels = [w.label for w in walls] or ["plate"]
        for k, label in enumerate(labels):
            found = spb_chains(mesh, label, mirrors)
            groups.append((k, list(range(len(chains), len(chains) + len(found)))))
            chains += found
        masks = [moving(ch) for ch in chains]
        chain_wall = [k for k, members in groups for _ in members]
        first: dict[int, tuple[int, int]] = {}
        again: dict[int, list[tuple[int, int]]] = {}
        for c, (ch, m) in enumerate(zip(chains, masks)):
            for i in np.flatnonzero(m):
                v = int(ch.vertices[i])
                if v in first:  # a junction moves once, as the first chain's vertex
                    m[i] = False
                    again.setdefault(v, []).append((c, i))
                else:
                    first[v] = (c, i)
        idx = [ch.vertices[m] for ch, m in zip(chains, masks)]
        where = np.array([(c, i) for c, m in enumerate(masks) for i in np.flatnonzero(m)],
                         int).reshape(-1, 2)
        starts = np.cumsum([0] + [len(ch.vertices) for ch in chains])
        movable = np.concatenate(idx) if idx else np.zeros(0, int)
        wall_of = np.array([chain_wall[c] for c in where[:, 0]], int)
        junctions = _junctions(mesh, chains, labels, movable, where, wall_of, again)
        at = np.zeros(len(mesh.points), bool)
        at[movable] = True
        return cls(mesh.faces, chains, groups, spb_fans(mesh, chains), movable,
                   where, starts[where[:, 0]] + where[:, 1],
                   np.concatenate([ch.vertices for ch in chains]) if chains
                   else np.zeros(0, int), masks, wall_of, junctions,
                   mesh.edges[at[mesh.edges].any(axis=1)])

    def junction_velocities(self, walls: tuple[Wall, ...], points: np.ndarray,
                            vel: np.ndarray, force: np.ndarray, speed, law: str = "force"
                            ) -> tuple[np.ndarray, np.ndarray]:
        """``vel`` (the moving vertices' velocities by the friction law) with each
        junction's replaced by ``law`` (:data:`orchestrate.physics.spb.JUNCTION_LAWS`):
        ``"force"``, ``speed(cos Psi)`` along the curve its two walls share with ``cos Psi``
        the share of the film's pull ``force`` (per moving vertex) along it; or
        ``"neighbours"``, the mean of its chain neighbours' velocities projected on it.
        Returns the velocities and the junctions' ``cos Psi`` (NaN for "neighbours")."""
        out = vel.copy()
        cos = np.full(len(self.junctions), np.nan)
        at = {(int(c), int(i)): k for k, (c, i) in enumerate(self.where)}
        for k, j in enumerate(self.junctions):
            point = points[self.movable[j.at]][None]
            normals = np.concatenate([walls[w].normal(point) for w in j.walls])
            if law == "neighbours":
                near = [vel[at[n]] if n in at else np.zeros(3) for n in j.neighbours]
                out[j.at] = junction_velocity(np.array(near), normals)
            else:
                cos[k] = junction_cos_psi(force[j.at], normals)
                out[j.at] = float(speed(np.array([cos[k]]))[0]) * shared_tangent(normals)
        return out, cos

    def dissipation_rate(self, contacts: list, law, vel: np.ndarray | None) -> float:
        """``sum_i v_i cos(Psi_i) l_i`` over the moving vertices (``contacts``: the film's
        contact angles, chain by chain; ``law`` the friction law); a junction by ``F . v``
        (``vel``: the moving vertices' velocities, needed only with junctions)."""
        total = 0.0
        for c, (ca, mask) in enumerate(zip(contacts, self.masks)):
            if self.junctions:
                mask = mask.copy()
                for j in self.junctions:
                    if self.where[j.at, 0] == c:
                        mask[self.where[j.at, 1]] = False
            total += float(np.sum(law.dissipation(ca.cos_psi[mask]) * ca.length[mask]))
        if self.junctions:
            force = np.concatenate([ca.force for ca in contacts])[self.flat]
            total += sum(float(force[j.at] @ vel[j.at]) for j in self.junctions)
        return total

    def within_walls(self, walls: tuple[Wall, ...], points: np.ndarray,
                     disp: np.ndarray) -> np.ndarray:
        """The displacements ``disp`` of the moving vertices made to keep each on its
        wall (``Wall.move``), a junction on both of its walls; ``points``: the mesh's."""
        p = points[self.movable]
        out = np.zeros_like(disp)
        for k, wall in enumerate(walls):
            mine = self.wall_of == k
            if mine.any():
                out[mine] = wall.move(p[mine], disp[mine])
        for j in self.junctions:  # along the shared curve, then back onto both walls
            a, b = (walls[w] for w in j.walls)
            q = p[j.at][None] + out[j.at]
            for _ in range(3):  # alternating projections (exact for a plane and a pillar)
                q = b.project(a.project(q))
            out[j.at] = q[0] - p[j.at]
        return out


def _junctions(mesh: Mesh, chains: list[SpbChain], labels: list[str], movable: np.ndarray,
               where: np.ndarray, wall_of: np.ndarray,
               again: dict[int, list[tuple[int, int]]]) -> list[Junction]:
    """The moving vertices that lie on a second wall: the end of a chain on each (or of
    one chain, the moment it reaches the other wall)."""
    if len(labels) < 2:
        return []
    out = []
    for at, v in enumerate(movable.tolist()):
        other = [k for k, label in enumerate(labels)
                 if k != wall_of[at] and label in mesh.labels and mesh.on_constraint(label)[v]]
        if not other:
            continue
        near = []
        for c, i in [tuple(where[at])] + again.get(v, []):
            n = len(chains[c].vertices)
            near += [(c, j) for j in (i - 1, i + 1) if 0 <= j < n]
        out.append(Junction(at, (int(wall_of[at]), other[0]), tuple(near)))
    return out
