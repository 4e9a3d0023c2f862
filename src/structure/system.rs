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
    /// of global degrees of freedom (`None`: fixed, not in the matrix).
    pub fn new<'a>(n: usize, elements: impl IntoIterator<Item = &'a [Option<usize>]>) -> Self {
        // Each entry as one key, column in the high half: sorted, the keys
        // are the pattern in column-major order (degrees of freedom are
        // far under 2³², the mesh's vertices bounded by its refinement).
        let key = |r: usize, c: usize| ((c as u64) << 32) | r as u64;
        let mut keys: Vec<u64> = (0..n).map(|c| key(c, c)).collect();
        for dofs in elements {
            for r in dofs.iter().flatten() {
                for c in dofs.iter().flatten() {
                    if r < c {
                        keys.push(key(*r, *c));
                    }
                }
            }
        }
        keys.sort_unstable();
        keys.dedup();
        let low = |k: u64| usize::try_from(k & 0xffff_ffff).unwrap_or(usize::MAX);
        let mut colptr = vec![0usize; n + 1];
        for &k in &keys {
            colptr[low(k >> 32) + 1] += 1;
        }
        for c in 0..n {
            colptr[c + 1] += colptr[c];
        }
        let rowval = keys.into_iter().map(low).collect();
        Self { n, colptr, rowval }
    }

    /// Where the entries of an element at the global degrees of freedom
    /// `dofs` (`None`: fixed) are stored, for [`Assembly::add_at`].
    pub fn slots(&self, dofs: &[Option<usize>]) -> Slots {
        let n = dofs.len();
        let mut entries = Vec::with_capacity(n * (n + 1) / 2);
        for (a, ra) in dofs.iter().enumerate() {
            let Some(r) = *ra else { continue };
            for (b, cb) in dofs.iter().enumerate() {
                let Some(c) = *cb else { continue };
                if r <= c {
                    entries.push((a, b, self.position(r, c)));
                }
            }
        }
        Slots { entries }
    }

    /// Where entry `(r, c)`, `r ≤ c`, of the pattern is stored.
    fn position(&self, r: usize, c: usize) -> Option<usize> {
        let (a, b) = (self.colptr[c], self.colptr[c + 1]);
        self.rowval[a..b].binary_search(&r).ok().map(|k| a + k)
    }
}

/// Where an element adds into a [`Pattern`]: `(a, b, position)` for each
/// of its entries in the upper triangle (`None`: not in the pattern).
#[derive(Debug, Clone)]
pub struct Slots {
    entries: Vec<(usize, usize, Option<usize>)>,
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

    /// Adds the element matrix `k` (`dofs.len()` square, symmetric) at the
    /// global degrees of freedom `dofs`; `None` entries (fixed) are
    /// skipped. Every pair of `dofs` must be in the pattern (the element
    /// was one of it), else the matrix is refused when it is finished.
    pub fn add(&mut self, dofs: &[Option<usize>], k: impl Fn(usize, usize) -> f64) {
        self.add_at(&self.pattern.slots(dofs), k);
    }

    /// Adds the element matrix `k` at the storage positions `slots` of
    /// [`Pattern::slots`] (one look-up for every matrix of an element).
    pub fn add_at(&mut self, slots: &Slots, k: impl Fn(usize, usize) -> f64) {
        for &(a, b, at) in &slots.entries {
            match at {
                Some(at) => self.values[at] += k(a, b),
                None => self.values[0] = f64::NAN,
            }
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

    /// `A x`.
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_system_solves_and_an_indefinite_one_is_refused() {
        let elements: [&[Option<usize>]; 2] = [&[Some(0), Some(1)], &[Some(1), None, Some(2)]];
        let pattern = Pattern::new(3, elements);
        let mut a = Assembly::new(&pattern);
        a.add(elements[0], |i, j| [[2.0, -1.0], [-1.0, 2.0]][i][j]);
        a.add(elements[1], |i, j| {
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
        let pattern = Pattern::new(2, two);
        let mut s = Assembly::new(&pattern);
        s.add(two[0], |i, j| [[1.0, 2.0], [2.0, 1.0]][i][j]);
        assert!(s.finish().factor(None).is_err());
    }

    #[test]
    fn an_element_outside_the_pattern_spoils_the_matrix() {
        let apart: [&[Option<usize>]; 2] = [&[Some(0), Some(1)], &[Some(2)]];
        let pattern = Pattern::new(3, apart);
        let mut a = Assembly::new(&pattern);
        a.add(apart[0], |i, j| if i == j { 2.0 } else { -1.0 });
        a.add(apart[1], |_, _| 1.0);
        assert!(a.clone().finish().factor(None).is_ok());
        a.add(&[Some(0), Some(2)], |_, _| 0.5);
        assert!(a.finish().factor(None).is_err());
    }
}
