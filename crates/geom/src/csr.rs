//! Compressed sparse rows: items bucketed by a small integer key, stored contiguously
//! (the grid's cells, the Delaunay adjacency, the blocked intervals of each circle).

/// Items grouped into `n` buckets, each bucket's items contiguous and in input order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Csr<T> {
    start: Vec<u32>,
    items: Vec<T>,
}

impl<T: Copy> Csr<T> {
    /// Bucket `entries` (bucket, item) into `n` buckets; a stable counting sort, so each
    /// bucket keeps the items in the order they were given.
    pub(crate) fn new(n: usize, entries: &[(u32, T)]) -> Csr<T> {
        let mut start = vec![0u32; n + 1];
        for (k, _) in entries {
            start[*k as usize + 1] += 1;
        }
        for k in 0..n {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        // Every slot is overwritten below; the entries' own items are just a valid filler.
        let mut items: Vec<T> = entries.iter().map(|e| e.1).collect();
        for &(k, item) in entries {
            items[fill[k as usize] as usize] = item;
            fill[k as usize] += 1;
        }
        Csr { start, items }
    }

    /// Number of buckets.
    pub(crate) fn buckets(&self) -> usize {
        self.start.len() - 1
    }

    /// Whether no bucket holds an item.
    pub(crate) fn has_no_items(&self) -> bool {
        self.items.is_empty()
    }

    /// Total number of items.
    pub(crate) fn num_items(&self) -> usize {
        self.items.len()
    }

    /// The items of bucket `k`.
    pub(crate) fn bucket(&self, k: usize) -> &[T] {
        &self.items[self.start[k] as usize..self.start[k + 1] as usize]
    }

    /// The items of bucket `k`, mutable (to sort them, say).
    pub(crate) fn bucket_mut(&mut self, k: usize) -> &mut [T] {
        &mut self.items[self.start[k] as usize..self.start[k + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_keep_input_order() {
        let c = Csr::new(4, &[(2, 'a'), (0, 'b'), (2, 'c'), (3, 'd'), (0, 'e')]);
        assert_eq!(c.buckets(), 4);
        assert_eq!(c.bucket(0), ['b', 'e']);
        assert_eq!(c.bucket(1), [] as [char; 0]);
        assert_eq!(c.bucket(2), ['a', 'c']);
        assert_eq!(c.bucket(3), ['d']);
        assert_eq!(c.num_items(), 5);
    }

    #[test]
    fn empty_input_gives_empty_buckets() {
        let c: Csr<u8> = Csr::new(3, &[]);
        assert!(c.has_no_items());
        assert!((0..3).all(|k| c.bucket(k).is_empty()));
    }
}
