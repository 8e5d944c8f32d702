//! The induction's priority queue: a 4-ary max-heap of packed keys. A key is one `u128`
//! (support, then leftmost occurrence reversed, then candidate index), so comparing two is one
//! integer comparison; four children per node halve the depth of a binary heap, and the four
//! are adjacent in memory (one or two cache lines), which is what a pop at the bottom of a
//! heap larger than the cache pays for.

/// A max-heap of keys.
#[derive(Debug, Default)]
pub(super) struct Queue {
    keys: Vec<u128>,
}

/// The key of a candidate: larger support first, then the leftmost `head`; `candidate` only
/// makes keys distinct.
#[inline]
pub(super) fn key(support: u32, head: u32, candidate: u32) -> u128 {
    (u128::from(support) << 64) | (u128::from(u32::MAX - head) << 32) | u128::from(candidate)
}

/// A key's (support, head, candidate).
#[inline]
pub(super) fn unkey(key: u128) -> (u32, u32, u32) {
    (
        (key >> 64) as u32,
        u32::MAX - (key >> 32) as u32,
        key as u32,
    )
}

impl Queue {
    pub(super) fn push(&mut self, key: u128) {
        let mut i = self.keys.len();
        self.keys.push(key);
        while i > 0 {
            let parent = (i - 1) / 4;
            let above = self.keys[parent];
            if above >= key {
                break;
            }
            self.keys[i] = above;
            i = parent;
        }
        self.keys[i] = key;
    }

    /// The greatest key.
    pub(super) fn peek(&self) -> Option<u128> {
        self.keys.first().copied()
    }

    pub(super) fn pop(&mut self) -> Option<u128> {
        let last = self.keys.pop()?;
        let Some(&top) = self.keys.first() else {
            return Some(last);
        };
        // Move `last` down from the root, the largest child up each level.
        let n = self.keys.len();
        let mut i = 0;
        loop {
            let first = 4 * i + 1;
            if first >= n {
                break;
            }
            let mut best = first;
            let mut best_key = self.keys[first];
            for c in first + 1..(first + 4).min(n) {
                let k = self.keys[c];
                if k > best_key {
                    best = c;
                    best_key = k;
                }
            }
            if best_key <= last {
                break;
            }
            self.keys[i] = best_key;
            i = best;
        }
        self.keys[i] = last;
        Some(top)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn keys_order_by_support_then_leftmost() {
        assert!(key(3, 10, 0) > key(2, 0, 9));
        assert!(key(2, 4, 0) > key(2, 5, 9));
        assert_eq!(unkey(key(7, 123, 45)), (7, 123, 45));
        assert_eq!(unkey(key(u32::MAX, 0, u32::MAX)), (u32::MAX, 0, u32::MAX));
    }

    proptest! {
        /// Pops come out in decreasing order, pushes and pops interleaved, against a sorted
        /// vector.
        #[test]
        fn pops_are_the_maximum(ops in prop::collection::vec(prop::option::of(0u128..50), 0..300)) {
            let mut q = Queue::default();
            let mut model: Vec<u128> = Vec::new();
            for op in ops {
                match op {
                    Some(k) => {
                        q.push(k);
                        model.push(k);
                    }
                    None => {
                        model.sort_unstable();
                        prop_assert_eq!(q.pop(), model.pop());
                    }
                }
            }
            model.sort_unstable();
            while let Some(k) = model.pop() {
                prop_assert_eq!(q.pop(), Some(k));
            }
            prop_assert_eq!(q.pop(), None);
        }
    }
}
