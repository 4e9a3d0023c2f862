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
/// for each (`keys[d]`: a vertex's rank and which of that vertex's
/// degrees of freedom it is): the permutation listing the degrees of
/// freedom in ascending key, ties by number, as QDLDL takes it (`perm[k]`
/// is the `k`-th pivot).
///
/// A counting sort: the keys are ranks below `#keys` and a few parts, so
/// one pass counts each key's degrees of freedom and a second lays them
/// out, in `O(#keys + largest key)` rather than a comparison sort's
/// `O(#keys log #keys)`.
pub(crate) fn by_key(keys: &[(usize, u8)]) -> Vec<usize> {
    let parts = keys
        .iter()
        .map(|&(_, p)| usize::from(p))
        .max()
        .map_or(1, |p| p + 1);
    let slot = |&(rank, part): &(usize, u8)| rank * parts + usize::from(part);
    let slots = keys.iter().map(slot).max().map_or(0, |s| s + 1);
    let mut start = vec![0usize; slots + 1];
    for key in keys {
        start[slot(key) + 1] += 1;
    }
    for s in 0..slots {
        start[s + 1] += start[s];
    }
    let mut perm = vec![0usize; keys.len()];
    for (d, key) in keys.iter().enumerate() {
        let at = &mut start[slot(key)];
        perm[*at] = d;
        *at += 1;
    }
    perm
}

#[cfg(test)]
mod tests {
    use super::by_key;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn the_counting_sort_orders_as_a_comparison_sort(
            keys in proptest::collection::vec((0usize..50, 0u8..3), 0..200)
        ) {
            let mut want: Vec<usize> = (0..keys.len()).collect();
            want.sort_by_key(|&d| (keys[d], d));
            prop_assert_eq!(by_key(&keys), want);
        }
    }
}
