//! A fill-reducing elimination order for the plate's systems, from its
//! vertex graph: approximate minimum degree (Amestoy, Davis & Duff 1996,
//! "An approximate minimum degree ordering algorithm", SIAM J. Matrix
//! Anal. Appl. 17(4); the `amd` crate) on the free vertices joined by the
//! mesh's edges, then every system's degrees of freedom numbered by the
//! vertex they belong to.
//!
//! A vertex's own degrees of freedom follow its rank; an edge's
//! (Morley's normal slope at the midpoint) is eliminated right after the
//! earlier of its free endpoints: every degree of freedom it couples with
//! lies on the two triangles beside it, so it belongs with that vertex's
//! side of any separator the order makes. Ordering the vertex graph rather
//! than each system's own graph costs a fraction of the time (one ordering
//! of `#vertices` nodes for the bending system's `#vertices + #edges`
//! unknowns and the in-plane system's `2 × #vertices`), at about the same
//! fill (`tests`).

use super::mesh::PlateMesh;

/// Each free vertex's rank in the elimination order (`None`: held): a
/// permutation of `0..#free vertices`.
pub(crate) fn vertex_ranks(mesh: &PlateMesh, held: &[bool]) -> Vec<Option<usize>> {
    let mut index = vec![None; mesh.vertices.len()];
    let mut free = 0usize;
    for (v, slot) in index.iter_mut().enumerate() {
        if !held[v] {
            *slot = Some(free);
            free += 1;
        }
    }
    // The vertex graph in compressed columns, both directions of every
    // edge between free vertices (rows unsorted: AMD sorts them).
    let mut colptr = vec![0usize; free + 1];
    let free_edges = || {
        mesh.edges
            .iter()
            .filter_map(|&[a, b]| index[a].zip(index[b]))
    };
    for (i, j) in free_edges() {
        colptr[i + 1] += 1;
        colptr[j + 1] += 1;
    }
    for c in 0..free {
        colptr[c + 1] += colptr[c];
    }
    let mut fill = colptr.clone();
    let mut rowval = vec![0usize; colptr[free]];
    for (i, j) in free_edges() {
        rowval[fill[i]] = j;
        fill[i] += 1;
        rowval[fill[j]] = i;
        fill[j] += 1;
    }
    let order = amd::order(free, &colptr, &rowval, &amd::Control::default())
        .map(|(p, _, _)| p)
        .unwrap_or_else(|_| (0..free).collect());
    let mut rank_of_free = vec![0usize; free];
    for (r, &v) in order.iter().enumerate() {
        rank_of_free[v] = r;
    }
    index
        .into_iter()
        .map(|i| i.map(|i| rank_of_free[i]))
        .collect()
}

/// The elimination order of a system's degrees of freedom from a sort key
/// for each (`keys[d]`, any totally ordered key): the permutation listing
/// the degrees of freedom in ascending key, as QDLDL takes it (`perm[k]`
/// is the `k`-th pivot).
pub(crate) fn by_key<K: Ord + Copy>(keys: &[K]) -> Vec<usize> {
    let mut perm: Vec<usize> = (0..keys.len()).collect();
    perm.sort_unstable_by_key(|&d| (keys[d], d));
    perm
}
