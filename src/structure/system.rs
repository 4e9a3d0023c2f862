//! Sparse symmetric positive definite systems of the plate: assembled
//! from element matrices on the sparsity pattern of their degrees of
//! freedom (built once per mesh, shared by the stiffness and the mass), factorized once by clarabel's QDLDL (an `LDLᵀ`
//! factorization in a given fill-reducing order, or its own approximate
//! minimum degree order; Davis, Amestoy & Duff 2004) and solved for any number of right-hand sides.

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings};

/// The sparsity of a symmetric matrix's upper triangle in compressed
/// sparse columns (rows sorted within each column, every diagonal entry
/// present), from the degrees of freedom of its elements: entry `(r, c)`,
/// `r ≤ c`, exists when an element holds both.
#[derive(Debug, Clone)]
pub struct Pattern {
    n: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
}

impl Pattern {
    /// The pattern of `n` degrees of freedom under `elements`, each a list
    /// of distinct global degrees of freedom below `n` (`None`: fixed, not
    /// in the matrix), with where each element's entries are stored.
    ///
    /// Built column by column from the elements holding each degree of
    /// freedom (an incidence list), so the storage position of every
    /// element entry is known as its column is laid out, without search.
    pub fn with_slots<E: AsRef<[Option<usize>]>>(n: usize, elements: &[E]) -> (Self, ElementSlots) {
        // The free degrees of freedom of element `e`: (local, global).
        let free = |e: usize| {
            elements[e]
                .as_ref()
                .iter()
                .enumerate()
                .filter_map(|(a, d)| d.map(|d| (a, d)))
        };
        // Elements by degree of freedom, in compressed rows; each element's
        // `m (m + 1) / 2` slots of its `m` free ones.
        let mut held = vec![0usize; n + 1];
        let mut start = Vec::with_capacity(elements.len() + 1);
        start.push(0);
        for e in 0..elements.len() {
            let mut m = 0;
            for (_, d) in free(e) {
                held[d + 1] += 1;
                m += 1;
            }
            start.push(start[e] + m * (m + 1) / 2);
        }
        for c in 0..n {
            held[c + 1] += held[c];
        }
        let mut holders = vec![0usize; held[n]];
        let mut fill = held.clone();
        for e in 0..elements.len() {
            for (_, d) in free(e) {
                holders[fill[d]] = e;
                fill[d] += 1;
            }
        }
        // Column c: the rows r ≤ c its holders share, sorted; `at[r]` their
        // positions while column c is laid out (`seen[r] == c`).
        let mut seen = vec![usize::MAX; n];
        let mut at = vec![0usize; n];
        let mut colptr = Vec::with_capacity(n + 1);
        colptr.push(0);
        let mut rowval = Vec::new();
        let mut slots = vec![(0u8, 0u8, 0usize); start[elements.len()]];
        let mut cursor = start.clone();
        for c in 0..n {
            let first = rowval.len();
            seen[c] = c;
            rowval.push(c);
            for &e in &holders[held[c]..held[c + 1]] {
                for (_, r) in free(e) {
                    if r <= c && seen[r] != c {
                        seen[r] = c;
                        rowval.push(r);
                    }
                }
            }
            rowval[first..].sort_unstable();
            for (k, &r) in rowval.iter().enumerate().skip(first) {
                at[r] = k;
            }
            colptr.push(rowval.len());
            for &e in &holders[held[c]..held[c + 1]] {
                for (b, _) in free(e).filter(|&(_, d)| d == c) {
                    for (a, r) in free(e).filter(|&(_, r)| r <= c) {
                        slots[cursor[e]] = (local(a), local(b), at[r]);
                        cursor[e] += 1;
                    }
                }
            }
        }
        (Self { n, colptr, rowval }, ElementSlots { start, slots })
    }

    /// The stored entries of this pattern's matrices that the degrees of
    /// freedom `keep` keeps: `keep[d]` is `d`'s number among the kept
    /// (#rows; numbered in ascending order, `None`: dropped), `n` of them.
    /// Found once and gathered from each matrix on the pattern
    /// ([`SymmetricMatrix::gather`]).
    pub fn restricted(&self, keep: &[Option<usize>], n: usize) -> Kept {
        let mut colptr = Vec::with_capacity(n + 1);
        colptr.push(0);
        let mut rowval = Vec::with_capacity(self.rowval.len());
        let mut entries = Vec::with_capacity(self.rowval.len());
        for c in 0..self.n {
            if keep[c].is_none() {
                continue;
            }
            for j in self.colptr[c]..self.colptr[c + 1] {
                if let Some(r) = keep[self.rowval[j]] {
                    rowval.push(r);
                    entries.push(j);
                }
            }
            colptr.push(rowval.len());
        }
        Kept {
            n,
            colptr,
            rowval,
            entries,
            of: self.rowval.len(),
        }
    }

    /// Where the entries of an element at the global degrees of freedom
    /// `dofs` are stored, by search: the oracle of [`Pattern::with_slots`].
    #[cfg(test)]
    fn slots(&self, dofs: &[Option<usize>]) -> Vec<Slot> {
        let mut entries = Vec::new();
        for (a, ra) in dofs.iter().enumerate() {
            let Some(r) = *ra else { continue };
            for (b, cb) in dofs.iter().enumerate() {
                let Some(c) = *cb else { continue };
                if r <= c {
                    let (lo, hi) = (self.colptr[c], self.colptr[c + 1]);
                    let k = self.rowval[lo..hi]
                        .binary_search(&r)
                        .expect("in the pattern");
                    entries.push((local(a), local(b), lo + k));
                }
            }
        }
        entries
    }
}

/// A local index of an element's degree of freedom (elements hold a few).
fn local(a: usize) -> u8 {
    u8::try_from(a).unwrap_or(u8::MAX)
}

/// Where an element adds one entry into a [`Pattern`]: its local row and
/// column, and the storage position of the entry in the upper triangle.
pub type Slot = (u8, u8, usize);

/// The [`Slot`]s of every element of a [`Pattern`], element by element.
#[derive(Debug, Clone)]
pub struct ElementSlots {
    /// `#elements + 1` offsets into `slots`.
    start: Vec<usize>,
    slots: Vec<Slot>,
}

impl ElementSlots {
    /// The slots of element `k`.
    pub fn of(&self, k: usize) -> &[Slot] {
        &self.slots[self.start[k]..self.start[k + 1]]
    }
}

/// The kept rows and columns of the matrices on a [`Pattern`]: their
/// pattern (compressed columns of the upper triangle, `n` columns) and,
/// per entry, where it is stored in the pattern's (`of` entries).
#[derive(Debug, Clone)]
pub struct Kept {
    n: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    entries: Vec<usize>,
    of: usize,
}

/// A symmetric matrix being assembled on a [`Pattern`].
#[derive(Debug, Clone)]
pub struct Assembly<'p> {
    pattern: &'p Pattern,
    values: Vec<f64>,
}

impl<'p> Assembly<'p> {
    /// The zero matrix of `pattern`.
    pub fn new(pattern: &'p Pattern) -> Self {
        Self {
            pattern,
            values: vec![0.0; pattern.rowval.len()],
        }
    }

    /// Adds the element matrix `k` (square, symmetric, indexed by the
    /// element's local degrees of freedom) at the storage positions
    /// `slots` of [`ElementSlots::of`].
    pub fn add_at(&mut self, slots: &[Slot], k: impl Fn(usize, usize) -> f64) {
        for &(a, b, at) in slots {
            self.values[at] += k(usize::from(a), usize::from(b));
        }
    }

    /// The assembled matrix.
    pub fn finish(self) -> SymmetricMatrix {
        let p = self.pattern;
        SymmetricMatrix {
            upper: CscMatrix::new(p.n, p.n, p.colptr.clone(), p.rowval.clone(), self.values),
        }
    }
}

/// A symmetric matrix stored as its upper triangle.
#[derive(Debug, Clone)]
pub struct SymmetricMatrix {
    upper: CscMatrix<f64>,
}

impl SymmetricMatrix {
    /// Order.
    pub fn n(&self) -> usize {
        self.upper.n
    }

    /// The matrix of the entries `kept` keeps, found on the pattern this
    /// matrix was assembled on ([`Pattern::restricted`]).
    pub fn gather(&self, kept: &Kept) -> SymmetricMatrix {
        debug_assert_eq!(self.upper.nzval.len(), kept.of);
        let nzval = kept.entries.iter().map(|&j| self.upper.nzval[j]).collect();
        SymmetricMatrix {
            upper: CscMatrix::new(
                kept.n,
                kept.n,
                kept.colptr.clone(),
                kept.rowval.clone(),
                nzval,
            ),
        }
    }

    /// `A x` for each of `K` vectors, the matrix read once for all of
    /// them (each product to the bit what the one-vector product of the
    /// tests makes).
    ///
    /// The vectors are interleaved (`x[i][k]`) so that an entry updates
    /// all of them from one place; column `c`'s own sums are held apart
    /// until the column ends (no earlier column of the upper triangle
    /// reaches row `c`), in the same order of additions.
    pub fn mul_block<const K: usize>(&self, xs: &[Vec<f64>; K]) -> [Vec<f64>; K] {
        let a = &self.upper;
        let x: Vec<[f64; K]> = (0..a.n)
            .map(|i| std::array::from_fn(|k| xs[k][i]))
            .collect();
        let mut y = vec![[0.0; K]; a.n];
        for c in 0..a.n {
            let xc = x[c];
            let mut yc = [0.0; K];
            let (f, e) = (a.colptr[c], a.colptr[c + 1]);
            for (&r, &v) in a.rowval[f..e].iter().zip(&a.nzval[f..e]) {
                if r == c {
                    for k in 0..K {
                        yc[k] += v * xc[k];
                    }
                } else {
                    let xr = x[r];
                    let yr = &mut y[r];
                    for k in 0..K {
                        yr[k] += v * xc[k];
                        yc[k] += v * xr[k];
                    }
                }
            }
            y[c] = yc;
        }
        std::array::from_fn(|k| y.iter().map(|yi| yi[k]).collect())
    }

    /// `A x`, one vector: the oracle of [`SymmetricMatrix::mul_block`].
    #[cfg(test)]
    pub fn mul(&self, x: &[f64]) -> Vec<f64> {
        let a = &self.upper;
        let mut y = vec![0.0; a.n];
        for c in 0..a.n {
            for k in a.colptr[c]..a.colptr[c + 1] {
                let (r, v) = (a.rowval[k], a.nzval[k]);
                y[r] += v * x[c];
                if r != c {
                    y[c] += v * x[r];
                }
            }
        }
        y
    }

    /// The `LDLᵀ` factorization in the elimination order `perm` (`perm[k]`
    /// the `k`-th pivot; `None`: QDLDL's own approximate minimum degree
    /// order of this matrix), refused unless the matrix is positive
    /// definite (every pivot positive): the number of pivots that were not.
    pub fn factor(&self, perm: Option<Vec<usize>>) -> Result<Factor, usize> {
        let n = self.upper.n;
        if perm.as_ref().is_some_and(|p| p.len() != n) {
            return Err(n);
        }
        let settings = QDLDLSettings {
            Dsigns: Some(vec![1; n]),
            regularize_enable: false,
            perm,
            ..QDLDLSettings::default()
        };
        let f = QDLDLFactorisation::new(&self.upper, Some(settings)).map_err(|_| n)?;
        let bad = f.D.iter().filter(|d| !d.is_finite() || **d <= 0.0).count();
        if bad > 0 {
            return Err(bad);
        }
        Ok(Factor { f })
    }
}

/// A factorized positive definite matrix.
#[derive(Debug)]
pub struct Factor {
    f: QDLDLFactorisation<f64>,
}

impl Factor {
    /// Entries of the factor `L`: the fill its order left.
    #[cfg(test)]
    pub fn fill(&self) -> usize {
        self.f.nnzL()
    }

    /// `A⁻¹ b`.
    pub fn solve(&mut self, b: &[f64]) -> Vec<f64> {
        let mut x = b.to_vec();
        self.f.solve(&mut x);
        x
    }

    /// `A⁻¹ b` for each of `K` right-hand sides, the factor read once for
    /// all of them: each solution's operations are [`Factor::solve`]'s, in
    /// its order (forward substitution with `L`, then `D⁻¹` and backward
    /// substitution with `Lᵀ` in one pass), so the solutions are its to the
    /// bit. `bs`: `K` vectors of the matrix's order.
    pub fn solve_block<const K: usize>(&self, bs: &[Vec<f64>; K]) -> [Vec<f64>; K] {
        let (perm, dinv) = (&self.f.perm, &self.f.Dinv);
        let l = &self.f.L;
        let n = dinv.len();
        // The permuted right-hand sides, interleaved: x[i][k].
        let mut x: Vec<[f64; K]> = perm
            .iter()
            .map(|&p| std::array::from_fn(|k| bs[k][p]))
            .collect();
        for i in 0..n {
            let xi = x[i];
            let (f, e) = (l.colptr[i], l.colptr[i + 1]);
            for (&r, &v) in l.rowval[f..e].iter().zip(&l.nzval[f..e]) {
                for k in 0..K {
                    x[r][k] -= v * xi[k];
                }
            }
        }
        for i in (0..n).rev() {
            let mut s = [0.0; K];
            let (f, e) = (l.colptr[i], l.colptr[i + 1]);
            for (&r, &v) in l.rowval[f..e].iter().zip(&l.nzval[f..e]) {
                for k in 0..K {
                    s[k] += v * x[r][k];
                }
            }
            for k in 0..K {
                x[i][k] *= dinv[i];
                x[i][k] -= s[k];
            }
        }
        let mut out: [Vec<f64>; K] = std::array::from_fn(|_| vec![0.0; n]);
        for (i, &p) in perm.iter().enumerate() {
            for k in 0..K {
                out[k][p] = x[i][k];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_system_solves_and_an_indefinite_one_is_refused() {
        let elements: [&[Option<usize>]; 2] = [&[Some(0), Some(1)], &[Some(1), None, Some(2)]];
        let (pattern, slots) = Pattern::with_slots(3, &elements);
        let mut a = Assembly::new(&pattern);
        a.add_at(slots.of(0), |i, j| [[2.0, -1.0], [-1.0, 2.0]][i][j]);
        a.add_at(slots.of(1), |i, j| {
            [[1.0, 5.0, -1.0], [5.0, 0.0, 0.0], [-1.0, 0.0, 1.0]][i][j]
        });
        let m = a.finish();
        // [[2,-1,0],[-1,3,-1],[0,-1,1]] x = b
        let x = [1.0, 2.0, 3.0];
        let b = m.mul(&x);
        assert_eq!(b, vec![0.0, 2.0, 1.0]);
        let got = m.factor(None).unwrap().solve(&b);
        assert!(got.iter().zip(x).all(|(g, x)| (g - x).abs() < 1e-12));
        let two: [&[Option<usize>]; 1] = [&[Some(0), Some(1)]];
        let (pattern, slots) = Pattern::with_slots(2, &two);
        let mut s = Assembly::new(&pattern);
        s.add_at(slots.of(0), |i, j| [[1.0, 2.0], [2.0, 1.0]][i][j]);
        assert!(s.finish().factor(None).is_err());
    }

    #[test]
    fn a_restricted_matrix_is_the_kept_rows_and_columns() {
        let elements: [&[Option<usize>]; 3] = [
            &[Some(0), Some(1), Some(3)],
            &[Some(1), Some(2)],
            &[Some(2), Some(3)],
        ];
        let (pattern, slots) = Pattern::with_slots(4, &elements);
        let mut a = Assembly::new(&pattern);
        for k in 0..3 {
            a.add_at(slots.of(k), |i, j| {
                if i == j {
                    4.0 + k as f64
                } else {
                    -1.0 - (i + j + k) as f64
                }
            });
        }
        let m = a.finish();
        let keep = [Some(0), None, Some(1), Some(2)];
        let r = m.gather(&pattern.restricted(&keep, 3));
        // Column j of each, by products with unit vectors.
        for (d, kept) in keep.iter().enumerate() {
            let Some(j) = *kept else { continue };
            let mut e = vec![0.0; 4];
            e[d] = 1.0;
            let full = m.mul(&e);
            let mut u = vec![0.0; 3];
            u[j] = 1.0;
            let got = r.mul(&u);
            let want: Vec<f64> = (0..4)
                .filter(|&i| keep[i].is_some())
                .map(|i| full[i])
                .collect();
            assert_eq!(got, want, "column {d}");
        }
    }

    #[test]
    fn block_products_and_solves_are_the_single_ones_to_the_bit() {
        // A chain of 40 unknowns with a few long couplings, positive definite.
        let n = 40;
        let mut elements: Vec<Vec<Option<usize>>> =
            (0..n - 1).map(|i| vec![Some(i), Some(i + 1)]).collect();
        elements.extend((0..n - 7).step_by(5).map(|i| vec![Some(i), Some(i + 7)]));
        let (pattern, slots) = Pattern::with_slots(n, &elements);
        let mut a = Assembly::new(&pattern);
        for (k, e) in elements.iter().enumerate() {
            let w = 1.0 + 0.1 * k as f64 + 0.01 * e.len() as f64;
            a.add_at(slots.of(k), |i, j| if i == j { 2.5 * w } else { -w });
        }
        let m = a.finish();
        let xs: [Vec<f64>; 3] = std::array::from_fn(|k| {
            (0..n)
                .map(|i| ((i * (k + 2)) as f64 * 0.37).sin())
                .collect()
        });
        let products = m.mul_block(&xs);
        let mut f = m.factor(None).unwrap();
        let solved = f.solve_block(&xs);
        for k in 0..3 {
            assert_eq!(products[k], m.mul(&xs[k]), "product {k}");
            assert_eq!(solved[k], f.solve(&xs[k]), "solve {k}");
        }
    }

    #[test]
    fn every_slot_is_where_its_pair_is_stored() {
        // Overlapping elements with fixed entries, out of order, and a
        // degree of freedom no element holds (its diagonal alone, zero).
        let elements: [&[Option<usize>]; 4] = [
            &[Some(4), Some(1), None, Some(2)],
            &[Some(2), Some(0)],
            &[None, Some(6), Some(4), Some(0)],
            &[Some(5)],
        ];
        let (pattern, slots) = Pattern::with_slots(7, &elements);
        for (k, dofs) in elements.iter().enumerate() {
            let mut got = slots.of(k).to_vec();
            let mut want = pattern.slots(dofs);
            got.sort_unstable();
            want.sort_unstable();
            assert_eq!(got, want, "element {k}");
        }
        for c in 0..7 {
            let rows = &pattern.rowval[pattern.colptr[c]..pattern.colptr[c + 1]];
            assert!(rows.windows(2).all(|w| w[0] < w[1]), "column {c} sorted");
        }
        assert_eq!(pattern.rowval[pattern.colptr[3]..pattern.colptr[4]], [3]);
    }
}
