//! Sparse accumulating eligibility trace for the Sarsa(lambda) critic.

/// Sparse eligibility trace: the non-zero entries in insertion order plus a slot map.
#[derive(Debug, Clone, Default)]
pub(crate) struct Trace {
    index: Vec<u32>,
    value: Vec<f64>,
    slot: Vec<u32>,
}

const EMPTY: u32 = u32::MAX;

impl Trace {
    pub(crate) fn new(size: usize) -> Self {
        Trace {
            index: Vec::new(),
            value: Vec::new(),
            slot: vec![EMPTY; size],
        }
    }

    pub(crate) fn add(&mut self, i: u32, x: f64) {
        let s = self.slot[i as usize];
        if s == EMPTY {
            self.slot[i as usize] = self.index.len() as u32;
            self.index.push(i);
            self.value.push(x);
        } else {
            self.value[s as usize] += x;
        }
    }

    pub(crate) fn decay(&mut self, factor: f64, cutoff: f64) {
        let mut k = 0;
        while k < self.index.len() {
            self.value[k] *= factor;
            if self.value[k].abs() < cutoff {
                self.slot[self.index[k] as usize] = EMPTY;
                self.index.swap_remove(k);
                self.value.swap_remove(k);
                if k < self.index.len() {
                    self.slot[self.index[k] as usize] = k as u32;
                }
            } else {
                k += 1;
            }
        }
    }

    /// The live entries `(index, value)` in order.
    pub(crate) fn entries(&self) -> impl Iterator<Item = (&u32, &f64)> {
        self.index.iter().zip(&self.value)
    }

    /// Number of live entries.
    pub(crate) fn len(&self) -> usize {
        self.index.len()
    }

    pub(crate) fn clear(&mut self) {
        for &i in &self.index {
            self.slot[i as usize] = EMPTY;
        }
        self.index.clear();
        self.value.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trace_add_decay_prune_clear() {
        let mut t = Trace::new(8);
        t.add(3, 1.0);
        t.add(5, 1.0);
        t.add(3, 1.0);
        assert_eq!(t.index, vec![3, 5]);
        assert_eq!(t.value, vec![2.0, 1.0]);
        t.decay(0.5, 0.6);
        assert_eq!(t.index, vec![3]);
        assert_eq!(t.slot[5], EMPTY);
        assert_eq!(t.slot[3], 0);
        t.clear();
        assert!(t.index.is_empty() && t.slot.iter().all(|s| *s == EMPTY));
    }
}
