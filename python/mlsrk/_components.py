"""Global connected components for a distributed run (docs/distributed.md).

Each process labels the components of its local neighbor graph (owned rows and halo,
cpp/include/mlsrk/time_stepping/connected_components.hpp). That graph is a subgraph of the
global one, and every global edge (i, j) is in the graph of i's owner (j is within one
support of i, hence in its halo), so the global components are the unions of local
components that share a particle. The shared particles are the halo rows and the owned rows
that were sent as halo: their (global id, local label) pairs are gathered on rank 0, which
joins the labels with one id and sends each process its local → global map. When every
process's rows form one component, the join needs only who sent whom a labelled halo row
(an allgather of P + 1 numbers; `_one_per_process`), with the same labels.

The gather on rank 0 is fine at a few processes; at 10³ it would be a tree (or a
distributed union–find over neighbouring processes only)."""

from __future__ import annotations

import numpy as np

__all__ = ["global_components"]


def _join(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest node of each node's component for the undirected edges (a, b), by min-label
    propagation with pointer jumping (vectorized; a few rounds for these short chains)."""
    lab = np.arange(n, dtype=np.int64)
    if len(a) == 0:
        return lab
    while True:
        m = np.minimum(lab[a], lab[b])
        new = lab.copy()
        np.minimum.at(new, a, m)
        np.minimum.at(new, b, m)
        # pointer jumping: a node takes its representative's label
        while True:
            jumped = new[new]
            if np.array_equal(jumped, new):
                break
            new = jumped
        if np.array_equal(new, lab):
            return lab
        lab = new


def _one_per_process(comm, labels: np.ndarray, count: int, sent) -> int | None:
    """The common case, without the gather: when every process's rows form one component
    (or none), process r's component joins process s's exactly when r sent s a labelled
    row as halo or s sent r one (a halo row carries its owner's kinematic flag, hence its
    label state). Then the global components are those of that graph of processes,
    numbered by their smallest rank as the general path numbers them. None: some process
    has several components (the caller takes the general path)."""
    size, rank = comm.Get_size(), comm.Get_rank()
    link = np.zeros(size + 1, dtype=np.int64)
    link[size] = count
    if count == 1:
        for r, rows in enumerate(sent):
            if len(rows) and np.any(labels[rows] >= 0):
                link[r] = 1
    table = np.empty((size, size + 1), dtype=np.int64)
    comm.Allgather(link, table)
    counts = table[:, size]
    if np.any(counts > 1):
        return None
    has = counts == 1
    # The processes' graph (an edge wherever either side sent the other a labelled row),
    # joined as the general path joins labels: each group named by its smallest rank.
    a, b = np.nonzero((table[:, :size] > 0) & has[:, None] & has[None, :])
    lab = _join(size, a, b)
    roots = np.unique(lab[has])
    if count == 1:
        labels[labels >= 0] = int(np.searchsorted(roots, lab[rank]))
    return len(roots)


def global_components(comm, labels: np.ndarray, count: int, ids: np.ndarray,
                      shared: np.ndarray, sent=None) -> int:
    """Makes `labels` (local labels of the local rows, −1 for none) global in place and
    returns the global count. ids: global ids of the local rows; shared: the local rows
    another process also holds (halo rows, and owned rows sent as halo); sent: per process,
    the local rows sent to it as halo (enables the one-component-per-process shortcut)."""
    if sent is not None:
        total = _one_per_process(comm, labels, count, sent)
        if total is not None:
            return total
    rows = shared[labels[shared] >= 0]
    send = np.stack([ids[rows].astype(np.int64), labels[rows].astype(np.int64)], axis=1)
    gathered = comm.gather((int(count), send), root=0)
    maps = None
    total = 0
    if comm.Get_rank() == 0:
        counts = np.array([c for c, _ in gathered], dtype=np.int64)
        offset = np.concatenate([[0], np.cumsum(counts)])
        pairs = np.concatenate([np.stack([s[:, 0], s[:, 1] + offset[r]], axis=1)
                                for r, (_, s) in enumerate(gathered)]) if len(gathered) else \
            np.empty((0, 2), dtype=np.int64)
        order = np.lexsort((pairs[:, 1], pairs[:, 0]))
        pairs = pairs[order]
        same = pairs[1:, 0] == pairs[:-1, 0]
        a, b = pairs[:-1, 1][same], pairs[1:, 1][same]
        root = _join(int(offset[-1]), a, b)
        uniq, compact = np.unique(root, return_inverse=True)
        total = len(uniq)
        maps = [compact[offset[r]:offset[r + 1]] for r in range(len(counts))]
    local_map = comm.scatter(maps, root=0)
    total = comm.bcast(total, root=0)
    have = labels >= 0
    labels[have] = local_map[labels[have]]
    return int(total)
