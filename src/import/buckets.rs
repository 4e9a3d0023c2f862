//! Grouping by a small integer key in linear time: a counting sort
//! (Cormen, Leiserson, Rivest & Stein, "Introduction to Algorithms", 3rd
//! ed., Sec. 8.2). The soup's edges and triangles are grouped by their
//! lowest vertex, so each group holds a handful and is sorted on its own:
//! `O(n)` plus small sorts where a comparison sort of the whole would be
//! `O(n log n)` over arrays far larger than any cache.

/// The items of `pairs`, grouped by key: `key_list` yields the same keys
/// as `pairs` (in the same order; it is gone through first, to count),
/// every key below `keys`. Returns the items in key order (in their order
/// within a key) and each key's start in them, `keys + 1` offsets.
pub(crate) fn bucketed<T: Copy + Default>(
    keys: usize,
    key_list: impl Iterator<Item = usize>,
    pairs: impl Iterator<Item = (usize, T)>,
) -> (Vec<T>, Vec<u32>) {
    let mut start = vec![0u32; keys + 1];
    for key in key_list {
        start[key + 1] += 1;
    }
    for k in 0..keys {
        start[k + 1] += start[k];
    }
    let mut items = vec![T::default(); start[keys] as usize];
    let mut next = start.clone();
    for (key, item) in pairs {
        items[next[key] as usize] = item;
        next[key] += 1;
    }
    (items, start)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn items_come_grouped_by_key_in_their_order() {
        let pairs = [(3, 'a'), (0, 'b'), (3, 'c'), (1, 'd'), (0, 'e')];
        let (items, start) = bucketed(5, pairs.iter().map(|p| p.0), pairs.iter().copied());
        assert_eq!(items, ['b', 'e', 'd', 'a', 'c']);
        assert_eq!(start, [0, 2, 3, 3, 5, 5]);
    }
}
