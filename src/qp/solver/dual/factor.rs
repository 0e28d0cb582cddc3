//! The factors of the dual active-set method, updated in place.
//!
//! With G = L Lᵀ and J = L⁻ᵀ (so J Jᵀ = G⁻¹ and JᵀGJ = I), the active normals
//! N (n × q) are kept in the form `Jᵀ N = [R; 0]`, R upper triangular q × q
//! (Goldfarb & Idnani 1983). Adding a constraint appends one column to R after
//! Givens rotations that zero the tail of `d = Jᵀ n`; dropping one deletes a
//! column of R and restores its triangle with Givens rotations. Each costs
//! O(n²) instead of a refactorisation. J's first q columns span the active
//! normals (in the G⁻¹ metric); the remaining n − q span the null space the
//! primal steps move in.
//!
//! Storage is column-major with stride n (column a at `a·n..a·n + n`), in
//! buffers sized once for the largest n. No allocation; indices stay below n·n
//! (n ≤ capacity checked in `reset`).

/// J and R of one solve.
pub(crate) struct Factor {
    capacity: usize,
    n: usize,
    q: usize,
    j: Vec<f64>,
    r: Vec<f64>,
    /// Per variable: the first index of its diagonal block of G (`reset`).
    block_start: Vec<usize>,
}

impl Factor {
    /// Buffers for up to `capacity` variables. Setup code: allocates.
    pub(crate) fn new(capacity: usize) -> Self {
        Self {
            capacity,
            n: 0,
            q: 0,
            j: vec![0.0; capacity * capacity],
            r: vec![0.0; capacity * capacity],
            block_start: vec![0; capacity],
        }
    }

    /// Largest n.
    pub(crate) fn capacity(&self) -> usize {
        self.capacity
    }

    /// Number of active constraints q.
    pub(crate) fn active(&self) -> usize {
        self.q
    }

    /// J, n × n column-major.
    pub(crate) fn j(&self) -> &[f64] {
        self.j.get(..self.n * self.n).unwrap_or(&[])
    }

    /// Starts from G (n × n column-major, symmetric; its lower triangle is read):
    /// J = L⁻ᵀ, no active constraint. False if n exceeds the capacity or G is
    /// not (numerically) positive definite.
    ///
    /// G is often block diagonal (the tick's P: the two legs' joints are coupled
    /// only by rows, never by the objective; the relaxed QP's slacks). L and L⁻¹
    /// then have the same blocks, so the factorisation and the inversion skip the
    /// zero blocks: one block per leg (two 6 × 6 instead of one 12 × 12 for COMAN's P).
    /// The blocks are found from G's exact zeros, so the result is the dense one.
    pub(crate) fn reset(&mut self, n: usize, g: &[f64]) -> bool {
        if n == 0 || n > self.capacity || g.len() < n * n || self.block_start.len() < n {
            return false;
        }
        self.n = n;
        self.q = 0;
        find_blocks(n, g, &mut self.block_start);
        let starts = &self.block_start[..n];
        // Cholesky G = L Lᵀ into r (L[row, col] at col·n + row).
        let l = &mut self.r;
        for c in 0..n {
            let b0 = starts[c];
            let mut diag = g[c * n + c];
            for t in b0..c {
                diag -= l[t * n + c] * l[t * n + c];
            }
            // Written so that NaN fails; a pivot this small relative to G's own
            // diagonal means G is not positive definite to working precision.
            let positive = diag > 1e-14 * g[c * n + c].abs() && diag > 0.0;
            if !positive {
                return false;
            }
            let pivot = diag.sqrt();
            l[c * n + c] = pivot;
            for row in (c + 1)..n {
                if starts[row] != b0 {
                    l[c * n + row] = 0.0;
                    continue;
                }
                let mut v = g[c * n + row];
                for t in b0..c {
                    v -= l[t * n + row] * l[t * n + c];
                }
                l[c * n + row] = v / pivot;
            }
        }
        // J = L⁻ᵀ: row a of J is column a of L⁻¹ (solve L m = e_a forwards);
        // zero outside a's block.
        for a in 0..n {
            for b in 0..a {
                self.j[b * n + a] = 0.0;
            }
            self.j[a * n + a] = 1.0 / l[a * n + a];
            for b in (a + 1)..n {
                if starts[b] != starts[a] {
                    self.j[b * n + a] = 0.0;
                    continue;
                }
                let mut s = 0.0;
                for t in a..b {
                    s += l[t * n + b] * self.j[t * n + a];
                }
                self.j[b * n + a] = -s / l[b * n + b];
            }
        }
        for v in l.iter_mut().take(n * n) {
            *v = 0.0;
        }
        true
    }

    /// Appends the constraint whose `d = Jᵀ n` is given (n entries; rotated in
    /// place). False (no change) if no room is left.
    pub(crate) fn add(&mut self, d: &mut [f64]) -> bool {
        let (n, q) = (self.n, self.q);
        if q >= n || d.len() < n {
            return false;
        }
        for i in ((q + 1)..n).rev() {
            let (a, b) = (d[i - 1], d[i]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (c, s) = (a / h, b / h);
            d[i - 1] = h;
            d[i] = 0.0;
            rotate_columns(&mut self.j, n, i - 1, c, s);
        }
        for t in 0..=q {
            self.r[q * n + t] = d[t];
        }
        self.q += 1;
        true
    }

    /// Removes the active constraint at position `pos` (0-based).
    pub(crate) fn remove(&mut self, pos: usize) {
        let (n, q) = (self.n, self.q);
        if pos >= q {
            return;
        }
        // Shift columns pos+1..q of R left: R becomes upper Hessenberg from pos.
        for c in pos..(q - 1) {
            for t in 0..=(c + 1) {
                self.r[c * n + t] = self.r[(c + 1) * n + t];
            }
        }
        for t in 0..q {
            self.r[(q - 1) * n + t] = 0.0;
        }
        // Restore the triangle: rotate rows (c, c+1), and J's columns alike.
        for c in pos..(q - 1) {
            let (a, b) = (self.r[c * n + c], self.r[c * n + c + 1]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (cs, sn) = (a / h, b / h);
            for cc in c..(q - 1) {
                let (x, y) = (self.r[cc * n + c], self.r[cc * n + c + 1]);
                self.r[cc * n + c] = cs * x + sn * y;
                self.r[cc * n + c + 1] = -sn * x + cs * y;
            }
            self.r[c * n + c + 1] = 0.0;
            rotate_columns(&mut self.j, n, c, cs, sn);
        }
        self.q -= 1;
    }

    /// Solves R out = rhs (q entries, backwards). False on a zero pivot.
    pub(crate) fn solve_r(&self, rhs: &[f64], out: &mut [f64]) -> bool {
        let (n, q) = (self.n, self.q);
        if rhs.len() < q || out.len() < q {
            return false;
        }
        for a in (0..q).rev() {
            let mut s = rhs[a];
            for b in (a + 1)..q {
                s -= self.r[b * n + a] * out[b];
            }
            let pivot = self.r[a * n + a];
            if pivot == 0.0 {
                return false;
            }
            out[a] = s / pivot;
        }
        true
    }

    /// Solves Rᵀ out = rhs (q entries, forwards). False on a zero pivot.
    pub(crate) fn solve_rt(&self, rhs: &[f64], out: &mut [f64]) -> bool {
        let (n, q) = (self.n, self.q);
        if rhs.len() < q || out.len() < q {
            return false;
        }
        for a in 0..q {
            let mut s = rhs[a];
            for b in 0..a {
                s -= self.r[a * n + b] * out[b];
            }
            let pivot = self.r[a * n + a];
            if pivot == 0.0 {
                return false;
            }
            out[a] = s / pivot;
        }
        true
    }
}

/// The diagonal blocks of G (n × n column-major, lower triangle read): writes
/// into `starts[i]` the first index of the block holding i. A block ends before
/// s when every entry G[r, c] with r ≥ s > c is exactly zero.
fn find_blocks(n: usize, g: &[f64], starts: &mut [usize]) {
    // first[r] = the first column c ≤ r with G[r, c] ≠ 0 (r itself if none),
    // then a suffix minimum: s starts a block iff min over r ≥ s of first[r] ≥ s.
    let mut reach = n;
    for r in (0..n).rev() {
        let first = (0..r).find(|&c| g[c * n + r] != 0.0).unwrap_or(r);
        reach = reach.min(first);
        // reach ≤ r; equality means no row from r on reaches left of r.
        starts[r] = usize::from(reach == r);
    }
    let mut start = 0;
    for (i, s) in starts.iter_mut().enumerate().take(n) {
        if *s == 1 {
            start = i;
        }
        *s = start;
    }
}

/// (J[:, a], J[:, a+1]) ← (c·J[:, a] + s·J[:, a+1], −s·J[:, a] + c·J[:, a+1]).
fn rotate_columns(j: &mut [f64], n: usize, a: usize, c: f64, s: f64) {
    let Some(block) = j.get_mut(a * n..(a + 2) * n) else {
        return;
    };
    let (left, right) = block.split_at_mut(n);
    for (x, y) in left.iter_mut().zip(right.iter_mut()) {
        let (u, v) = (*x, *y);
        *x = c * u + s * v;
        *y = -s * u + c * v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// G = AᵀA + I (n × n column-major) with every entry between different
    /// blocks of `split` (block starts) zeroed, as the tick's P and the relaxed
    /// QP's Hessian are: still positive definite (a principal block of each).
    fn blocked_spd(n: usize, seed: &[f64], splits: &[usize]) -> Vec<f64> {
        let block = |i: usize| splits.iter().filter(|&&s| s <= i).count();
        let mut g = vec![0.0; n * n];
        for c in 0..n {
            for r in 0..n {
                if block(r) != block(c) {
                    continue;
                }
                let mut s = if r == c { 1.0 } else { 0.0 };
                for k in 0..n {
                    s += seed[(k * n + r) % seed.len()] * seed[(k * n + c) % seed.len()];
                }
                g[c * n + r] = s;
            }
        }
        g
    }

    #[test]
    fn blocks_are_found_from_exact_zeros() {
        let n = 5;
        let g = blocked_spd(n, &[0.3, -0.7, 1.1, 0.2, -0.4, 0.9, 0.5], &[2, 3]);
        let mut starts = vec![9; n];
        find_blocks(n, &g, &mut starts);
        assert_eq!(starts, vec![0, 0, 2, 3, 3]);
        let dense = blocked_spd(n, &[0.3, -0.7, 1.1, 0.2, -0.4, 0.9, 0.5], &[]);
        find_blocks(n, &dense, &mut starts);
        assert_eq!(starts, vec![0; n]);
    }

    proptest! {
        /// With or without blocks, J = L⁻ᵀ: upper triangular and JᵀGJ = I.
        #[test]
        fn the_block_factor_inverts_g(
            seed in proptest::collection::vec(-1.0f64..1.0, 7..40),
            n in 1usize..14,
            cut_a in 0usize..14,
            cut_b in 0usize..14,
        ) {
            let splits: Vec<usize> = [cut_a, cut_b].into_iter().filter(|&c| c > 0 && c < n).collect();
            let g = blocked_spd(n, &seed, &splits);
            let mut f = Factor::new(14);
            prop_assert!(f.reset(n, &g));
            let j = f.j();
            for c in 0..n {
                for r in (c + 1)..n {
                    prop_assert_eq!(j[c * n + r], 0.0);
                }
            }
            for a in 0..n {
                for b in 0..n {
                    // (JᵀGJ)[a, b] = Σ J[r, a] G[r, s] J[s, b]
                    let mut v = 0.0;
                    for r in 0..n {
                        for s in 0..n {
                            v += j[a * n + r] * g[s * n + r] * j[b * n + s];
                        }
                    }
                    let want = if a == b { 1.0 } else { 0.0 };
                    prop_assert!((v - want).abs() < 1e-9, "({a}, {b}): {v}");
                }
            }
        }
    }
}
