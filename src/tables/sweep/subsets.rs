//! Which subsets of the pool a size fits: all of them, in lexicographic order, when there
//! are at most `max_subsets`; otherwise a uniform sample without replacement, drawn from
//! the sweep's own stream and fitted in lexicographic order.

use std::collections::BTreeSet;

use crate::random::Stream;

/// A subset: pool indices, ascending.
pub type Subset = Vec<u16>;

/// C(n, k), or `None` above `u128`.
pub fn binomial(n: usize, k: usize) -> Option<u128> {
    if k > n {
        return Some(0);
    }
    let k = k.min(n - k);
    let mut c: u128 = 1;
    for i in 0..k {
        // c · (n − i) / (i + 1) stays an integer at every step.
        c = c.checked_mul((n - i) as u128)? / (i as u128 + 1);
    }
    Some(c)
}

/// The subsets of one size, in fit order, and whether they are a sample.
pub enum Chosen {
    All { n: usize, k: usize },
    Sample(Vec<Subset>),
}

impl Chosen {
    pub fn sampled(&self) -> bool {
        matches!(self, Chosen::Sample(_))
    }

    /// Every chosen subset, in fit order.
    pub fn into_subsets(self) -> Box<dyn Iterator<Item = Subset>> {
        match self {
            Chosen::All { n, k } => Box::new(Lexicographic::new(n, k)),
            Chosen::Sample(list) => Box::new(list.into_iter()),
        }
    }
}

pub fn choose(n: usize, k: usize, max_subsets: usize, stream: &mut Stream) -> Chosen {
    match binomial(n, k) {
        Some(total) if total <= max_subsets as u128 => Chosen::All { n, k },
        _ => Chosen::Sample(sample(n, k, max_subsets, stream)),
    }
}

/// `m` distinct k-subsets of 0..n, each drawn uniformly (a partial Fisher-Yates shuffle)
/// and kept when new: a uniform sample without replacement, in lexicographic order. Only
/// called with m < C(n, k), so it ends.
fn sample(n: usize, k: usize, m: usize, stream: &mut Stream) -> Vec<Subset> {
    if n <= MASK_BITS {
        distinct(n, k, m, stream, mask).into_iter().rev().map(indices).collect()
    } else {
        distinct(n, k, m, stream, sorted).into_iter().collect()
    }
}

/// The first `m` distinct subsets the draws give, as `key` tells them apart and orders them.
fn distinct<K: Ord>(n: usize, k: usize, m: usize, stream: &mut Stream, key: fn(&[u16]) -> K) -> BTreeSet<K> {
    let mut chosen = BTreeSet::new();
    let mut deck: Vec<u16> = (0..n as u16).collect();
    while chosen.len() < m {
        for i in 0..k {
            let j = i + stream.below((n - i) as u64) as usize;
            deck.swap(i, j);
        }
        chosen.insert(key(&deck[..k]));
    }
    chosen
}

const MASK_BITS: usize = u128::BITS as usize;

/// A subset of a pool of at most 128 as one bit per index, index 0 the highest: for
/// subsets of one size, ascending index lists in lexicographic order are their masks in
/// descending order (the first index where two lists differ is the highest bit where the
/// masks do, set in the one whose index is smaller).
fn mask(subset: &[u16]) -> u128 {
    subset.iter().fold(0, |mask, &i| mask | 1 << (MASK_BITS - 1 - i as usize))
}

/// The indices of `mask`, ascending.
fn indices(mut mask: u128) -> Subset {
    let mut subset = Vec::with_capacity(mask.count_ones() as usize);
    while mask != 0 {
        let i = mask.leading_zeros();
        subset.push(i as u16);
        mask &= !(1 << (MASK_BITS as u32 - 1 - i));
    }
    subset
}

fn sorted(subset: &[u16]) -> Subset {
    let mut subset = subset.to_vec();
    subset.sort_unstable();
    subset
}

/// The k-subsets of 0..n in lexicographic order.
struct Lexicographic {
    n: usize,
    current: Option<Subset>,
}

impl Lexicographic {
    fn new(n: usize, k: usize) -> Lexicographic {
        Lexicographic { n, current: (k <= n).then(|| (0..k as u16).collect()) }
    }
}

impl Iterator for Lexicographic {
    type Item = Subset;

    fn next(&mut self) -> Option<Subset> {
        let out = self.current.clone()?;
        let k = out.len();
        let mut next = out.clone();
        // The rightmost index that can still move right, then its successors packed after it.
        let movable = (0..k).rev().find(|&i| (next[i] as usize) < self.n - k + i);
        self.current = movable.map(|i| {
            next[i] += 1;
            for j in i + 1..k {
                next[j] = next[j - 1] + 1;
            }
            next
        });
        Some(out)
    }
}

/// The six orders of a triple: which of its points is the frame's origin (first) and
/// which fixes its x axis (second).
pub const TRIPLE_ORDERS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lexicographic_enumerates_every_subset_once_in_order() {
        let all: Vec<Subset> = Lexicographic::new(6, 3).collect();
        assert_eq!(all.len(), 20);
        assert_eq!(all[0], vec![0, 1, 2]);
        assert_eq!(all[19], vec![3, 4, 5]);
        assert!(all.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(Lexicographic::new(4, 4).count(), 1);
        assert_eq!(binomial(16, 8), Some(12870));
        assert_eq!(binomial(3, 5), Some(0));
    }

    #[test]
    fn a_sample_is_deterministic_for_a_seed_and_has_no_subset_twice() {
        let draw = |seed| match choose(16, 8, 500, &mut Stream::for_node(seed, "sweep/test/8")) {
            Chosen::Sample(list) => list,
            Chosen::All { .. } => panic!("12870 subsets exceed 500"),
        };
        let (a, b, c) = (draw(1), draw(1), draw(2));
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_eq!(a.len(), 500);
        assert!(a.windows(2).all(|w| w[0] < w[1]), "sorted and distinct");
        assert!(a.iter().all(|s| s.len() == 8 && s.windows(2).all(|w| w[0] < w[1]) && s[7] < 16));
        // One short of all: the sample still ends, without repeats.
        let nearly = match choose(7, 3, 34, &mut Stream::for_node(3, "x")) {
            Chosen::Sample(list) => list,
            Chosen::All { .. } => panic!("35 subsets exceed 34"),
        };
        assert_eq!(nearly.len(), 34);
        assert!(matches!(choose(7, 3, 35, &mut Stream::for_node(3, "x")), Chosen::All { .. }));
    }

    #[test]
    fn masks_keep_the_index_lists_sample_and_order() {
        for (n, k, m) in [(16, 8, 500), (40, 3, 900), (128, 5, 300), (7, 3, 34)] {
            let by_masks = sample(n, k, m, &mut Stream::for_node(n as u64, "sweep/test"));
            let by_lists: Vec<Subset> = distinct(n, k, m, &mut Stream::for_node(n as u64, "sweep/test"), sorted).into_iter().collect();
            assert_eq!(by_masks, by_lists, "n {n}, k {k}");
        }
        assert_eq!(indices(mask(&[0, 5, 127])), vec![0, 5, 127]);
    }
}
