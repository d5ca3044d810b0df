//! The continuous states as the solver carries them: up to [`INLINE`] of them in place, so that the
//! copies the solver makes at each step are copies of an array and allocate nothing; more on the
//! heap, in buffers that a dropped copy gives back to this thread's pool and the next copy takes,
//! so that those allocate nothing either once the solver has made its first steps.

use differential_equations::traits::State;
use std::cell::RefCell;

thread_local! {
    /// The buffers of dropped heap states, for the next copies.
    static POOL: RefCell<Vec<Vec<f64>>> = const { RefCell::new(Vec::new()) };
}

/// The most buffers kept (a solver holds some fifteen copies at a time).
const POOLED: usize = 64;

/// A buffer of `n` zeros, from the pool where it has one.
fn buffer(n: usize) -> Vec<f64> {
    let pooled = POOL
        .try_with(|p| p.try_borrow_mut().ok().and_then(|mut p| p.pop()))
        .ok()
        .flatten();
    match pooled {
        Some(mut v) => {
            v.clear();
            v.resize(n, 0.0);
            v
        }
        None => vec![0.0; n],
    }
}

/// The most states kept in place.
pub(crate) const INLINE: usize = 32;

// The inline variant is large on purpose: a copy of it is the copy of an array, not an
// allocation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub(crate) enum States {
    Inline { len: usize, x: [f64; INLINE] },
    Heap(Vec<f64>),
}

impl Clone for States {
    fn clone(&self) -> States {
        match self {
            States::Inline { len, x } => States::Inline { len: *len, x: *x },
            States::Heap(v) => {
                let mut copy = buffer(v.len());
                copy.copy_from_slice(v);
                States::Heap(copy)
            }
        }
    }
}

impl Drop for States {
    fn drop(&mut self) {
        if let States::Heap(v) = self {
            let v = std::mem::take(v);
            // A thread that is ending, or a pool in use, just frees the buffer.
            let _ = POOL.try_with(|p| {
                if let Ok(mut p) = p.try_borrow_mut() {
                    if p.len() < POOLED {
                        p.push(v);
                    }
                }
            });
        }
    }
}

impl States {
    pub(crate) fn from_slice(x: &[f64]) -> States {
        if x.len() <= INLINE {
            let mut inline = [0.0; INLINE];
            inline[..x.len()].copy_from_slice(x);
            States::Inline {
                len: x.len(),
                x: inline,
            }
        } else {
            let mut v = buffer(x.len());
            v.copy_from_slice(x);
            States::Heap(v)
        }
    }

    pub(crate) fn as_slice(&self) -> &[f64] {
        match self {
            States::Inline { len, x } => &x[..*len],
            States::Heap(v) => v,
        }
    }

    pub(crate) fn as_mut_slice(&mut self) -> &mut [f64] {
        match self {
            States::Inline { len, x } => &mut x[..*len],
            States::Heap(v) => v,
        }
    }
}

impl State<f64> for States {
    fn len(&self) -> usize {
        self.as_slice().len()
    }

    fn get_component(&self, index: usize) -> f64 {
        self.as_slice()[index]
    }

    fn set_component(&mut self, index: usize, value: f64) {
        self.as_mut_slice()[index] = value;
    }

    fn map_components_mut<F>(&mut self, mut f: F)
    where
        F: FnMut(usize, &mut f64),
    {
        for (i, x) in self.as_mut_slice().iter_mut().enumerate() {
            f(i, x);
        }
    }

    fn zeros_like(&self) -> States {
        match self {
            States::Inline { len, .. } => States::Inline {
                len: *len,
                x: [0.0; INLINE],
            },
            States::Heap(v) => States::Heap(buffer(v.len())),
        }
    }

    fn zeros() -> States {
        States::Inline {
            len: 0,
            x: [0.0; INLINE],
        }
    }

    fn mul_add_assign(&mut self, alpha: f64, other: &States) {
        for (s, o) in self.as_mut_slice().iter_mut().zip(other.as_slice()) {
            *s += alpha * o;
        }
    }

    fn scale_mut(&mut self, alpha: f64) {
        for s in self.as_mut_slice() {
            *s *= alpha;
        }
    }

    fn copy_from_state(&mut self, other: &States) {
        match (&mut *self, other) {
            (States::Heap(a), States::Heap(b)) if a.len() == b.len() => a.copy_from_slice(b),
            _ => *self = other.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_few_states_stay_in_place_and_many_go_to_the_heap_with_the_same_arithmetic() {
        for n in [0, 3, INLINE, INLINE + 1] {
            let x: Vec<f64> = (0..n).map(|k| k as f64).collect();
            let mut s = States::from_slice(&x);
            assert_eq!(matches!(s, States::Inline { .. }), n <= INLINE, "{n}");
            assert_eq!(s.as_slice(), x.as_slice());
            let twice = s.clone();
            s.mul_add_assign(0.5, &twice);
            s.scale_mut(2.0);
            let expected: Vec<f64> = x.iter().map(|v| 3.0 * v).collect();
            assert_eq!(s.as_slice(), expected.as_slice());
            assert_eq!(State::len(&s.zeros_like()), n);
        }
    }

    #[test]
    fn copies_of_many_states_reuse_the_buffers_of_dropped_ones() {
        let x: Vec<f64> = (0..100).map(f64::from).collect();
        let s = States::from_slice(&x);
        // As a solver does: a dozen copies alive at a time, made and dropped at every step.
        let step = || {
            let copies: Vec<States> = (0..12).map(|_| s.clone()).collect();
            let zeros = s.zeros_like();
            assert!(copies.iter().all(|c| c.as_slice() == x.as_slice()));
            assert!(zeros.as_slice().iter().all(|&z| z == 0.0));
            copies.len()
        };
        step();
        let mut copies = Vec::with_capacity(12);
        let counted = allocation_counter::measure(|| {
            for _ in 0..1000 {
                copies.push(step());
                copies.clear();
            }
        });
        // The Vec of copies in `step` is the test's own: one allocation a step.
        assert_eq!(counted.count_total, 1000, "{counted:?}");
    }
}
