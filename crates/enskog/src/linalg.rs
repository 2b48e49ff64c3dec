//! Small dense linear algebra for the s × s Sonine systems, allocation-free after construction.
//!
//! The systems have s ≤ a few tens, so a row-major matrix and LU with partial pivoting in
//! preallocated buffers are faster than a general library (no allocation, no dispatch); this is the
//! only numerical infrastructure written here, and it is tested against direct products.

use crate::Error;
use std::ops::{Index, IndexMut};

/// Calls `$body` with `$S` a `const usize` equal to the species count `$s` for the common small
/// mixtures (1 ≤ s ≤ 5) and 0 otherwise: kernels written once over `0..sized::<S>(s)` then run with
/// compile-time trip counts (unrolled, bounds checks folded) where it matters, and generically
/// for any other s.
#[macro_export]
#[doc(hidden)]
macro_rules! with_size {
    ($s:expr, $S:ident => $body:expr) => {
        match $s {
            1 => {
                const $S: usize = 1;
                $body
            }
            2 => {
                const $S: usize = 2;
                $body
            }
            3 => {
                const $S: usize = 3;
                $body
            }
            4 => {
                const $S: usize = 4;
                $body
            }
            5 => {
                const $S: usize = 5;
                $body
            }
            _ => {
                const $S: usize = 0;
                $body
            }
        }
    };
}

/// [`with_size!`] for the LU kernels, which are small enough to instantiate for every n ≤ 12.
macro_rules! with_lu_size {
    ($n:expr, $N:ident => $body:expr) => {
        match $n {
            1 => {
                const $N: usize = 1;
                $body
            }
            2 => {
                const $N: usize = 2;
                $body
            }
            3 => {
                const $N: usize = 3;
                $body
            }
            4 => {
                const $N: usize = 4;
                $body
            }
            5 => {
                const $N: usize = 5;
                $body
            }
            6 => {
                const $N: usize = 6;
                $body
            }
            7 => {
                const $N: usize = 7;
                $body
            }
            8 => {
                const $N: usize = 8;
                $body
            }
            9 => {
                const $N: usize = 9;
                $body
            }
            10 => {
                const $N: usize = 10;
                $body
            }
            11 => {
                const $N: usize = 11;
                $body
            }
            12 => {
                const $N: usize = 12;
                $body
            }
            _ => {
                const $N: usize = 0;
                $body
            }
        }
    };
}

/// `$body` with `$K` a `const usize` equal to S − 1 for the compile-time species counts S = 3, 4, 5
/// of [`with_size!`] (the (S − 1) × (S − 1) reduced systems), and 0 (any size) otherwise.
macro_rules! with_reduced_size {
    ($S:ident, $K:ident => $body:expr) => {
        match $S {
            3 => {
                const $K: usize = 2;
                $body
            }
            4 => {
                const $K: usize = 3;
                $body
            }
            5 => {
                const $K: usize = 4;
                $body
            }
            _ => {
                const $K: usize = 0;
                $body
            }
        }
    };
}

/// The loop bound of a size-specialised kernel: `S` when it is a compile-time size, else the
/// run-time `s` (see [`with_size!`]).
#[inline(always)]
pub const fn sized<const S: usize>(s: usize) -> usize {
    if S == 0 { s } else { S }
}

/// The reduced layout of an s-species system whose equation r is replaced by a constraint (the
/// mass-flux systems, spec §14.1; the I_ijℓ Laplacian, spec §10.2): the s − 1 reduced indices ii
/// are the species themselves, except that the last species s − 1 takes the index of r (so that
/// going between the layouts moves one row). Returns the species at reduced index ii.
#[inline(always)]
pub(crate) fn reduced_species(s: usize, r: usize, ii: usize) -> usize {
    if ii == r { s - 1 } else { ii }
}

/// The reduced index of species i ≠ r in the layout of [`reduced_species`].
#[inline(always)]
pub(crate) fn reduced_index(s: usize, r: usize, i: usize) -> usize {
    if i == s - 1 { r } else { i }
}

/// Row-major dense matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Mat {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Mat {
    /// A zero matrix.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self { rows, cols, data: vec![0.0; rows * cols] }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Sets every entry to `v`.
    pub fn fill(&mut self, v: f64) {
        self.data.fill(v);
    }

    /// Overwrites every entry with `f(i, j)`.
    pub fn set_with(&mut self, mut f: impl FnMut(usize, usize) -> f64) {
        for i in 0..self.rows {
            for j in 0..self.cols {
                self.data[i * self.cols + j] = f(i, j);
            }
        }
    }

    /// Row i.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// Row i, mutable.
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// All entries, row-major.
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// All entries, row-major, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.data
    }

    /// Σ of all entries.
    pub fn sum(&self) -> f64 {
        self.data.iter().sum()
    }

    /// The matrix as a list of rows times `factor`, an exact zero as +0 (x + 0 turns −0 into +0 and
    /// leaves every other value as it is).
    pub fn to_rows(&self, factor: f64) -> Vec<Vec<f64>> {
        (0..self.rows).map(|i| self.row(i).iter().map(|x| x * factor + 0.0).collect()).collect()
    }
}

impl Index<(usize, usize)> for Mat {
    type Output = f64;
    #[inline]
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        &self.data[i * self.cols + j]
    }
}

impl IndexMut<(usize, usize)> for Mat {
    #[inline]
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        &mut self.data[i * self.cols + j]
    }
}

/// [`all_finite`] for short slices, always inlined (for the few values of a Newton step, whose
/// length the caller knows at compile time): Σ (x − x) is 0 exactly when every x is finite.
#[allow(clippy::eq_op)] // x − x is the point: it is NaN exactly when x is not finite.
#[inline(always)]
pub(crate) fn all_finite_short(values: &[f64]) -> bool {
    values.iter().fold(-0.0, |acc, &x| acc + (x - x)) == 0.0
}

/// Whether every value is finite, first by the plain sum Σ x: a NaN operand makes an IEEE sum NaN
/// and an infinite one makes it ±∞ or NaN, so a finite Σ x (σ − σ = 0) proves every x finite with
/// one addition per value. Only when Σ x is not finite (some x is not, or finite values overflowed)
/// does the exact test of [`all_finite_short`] decide. No early exit, so the loops have no branch per
/// value; for long slices, such as a batch record, eight independent sums, which the compiler packs
/// in pairs.
#[allow(clippy::eq_op)] // σ − σ is the point: it is NaN exactly when σ is not finite.
pub(crate) fn all_finite(values: &[f64]) -> bool {
    let sum = if values.len() < 16 { values.iter().sum::<f64>() } else { sum8(values) };
    sum - sum == 0.0 || all_finite_exact(values)
}

/// The exact test of [`all_finite`] (the rare case of a non-finite Σ x), out of line so that the
/// caller's sum need not keep the loaded values for it.
#[cold]
#[inline(never)]
fn all_finite_exact(values: &[f64]) -> bool {
    all_finite_short(values)
}

/// Σ x in eight independent sums (packed in pairs by the compiler), added up at the end.
#[inline(always)]
fn sum8(values: &[f64]) -> f64 {
    let chunks = values.chunks_exact(8);
    let tail: f64 = chunks.remainder().iter().sum();
    let mut acc = [0.0; 8];
    for c in chunks {
        for k in 0..8 {
            acc[k] += c[k];
        }
    }
    acc.iter().sum::<f64>() + tail
}

/// 1/u for a single pivot u (a 1 × 1 system, or a determinant), or None when u is singular: the
/// verdict of [`factors_regular`] for one pivot, u·(1/u) finite (u = 0: 0·∞; u non-finite: ∞·0 or
/// NaN; |u| < 2⁻¹⁰²⁴, whose reciprocal overflows).
#[allow(clippy::eq_op)] // q − q is NaN exactly when q is not finite.
#[inline(always)]
pub(crate) fn reciprocal_pivot(u: f64) -> Option<f64> {
    let inv = 1.0 / u;
    let q = u * inv;
    (q - q == 0.0).then_some(inv)
}

/// A 2 × 2 LU factorisation held in registers (the s = 3 HCS Newton and derivative systems, and the
/// elimination behind [`Lu::factor`] for n = 2): pivot on the larger of |a_00|, |a_10|, then
/// l = a_10/u_00, u_11 = a_11 − l u_01, with the reciprocal pivots 1/u_00, 1/u_11 taken once for every
/// solve, and the verdict of [`factors_regular`] (a non-finite l or u_01 makes u_11 non-finite, through
/// l u_01 or 0·∞).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Lu2 {
    swap: bool,
    u00: f64,
    u01: f64,
    l: f64,
    u11: f64,
    inv00: f64,
    inv11: f64,
}

impl Lu2 {
    /// The factors of the row-major `a`, or None if singular.
    #[allow(clippy::eq_op)] // q − q is NaN exactly when q is not finite.
    #[inline(always)]
    pub(crate) fn factor(a: [f64; 4]) -> Option<Self> {
        let swap = a[2].abs() > a[0].abs();
        let [u00, u01, a10, a11] = if swap { [a[2], a[3], a[0], a[1]] } else { a };
        let l = a10 / u00;
        let u11 = a11 - l * u01;
        let (inv00, inv11) = (1.0 / u00, 1.0 / u11);
        let q = u00 * inv00 + u11 * inv11;
        (q - q == 0.0).then_some(Self { swap, u00, u01, l, u11, inv00, inv11 })
    }

    /// x with A x = b: the rows swapped as in the factorisation, x_1 = (b_1 − l b_0)·(1/u_11),
    /// x_0 = (b_0 − u_01 x_1)·(1/u_00), as [`Lu::substitute`] does for n = 2.
    #[inline(always)]
    pub(crate) fn solve(&self, b: [f64; 2]) -> [f64; 2] {
        let [b0, b1] = if self.swap { [b[1], b[0]] } else { b };
        let x1 = (b1 - self.l * b0) * self.inv11;
        [(b0 - self.u01 * x1) * self.inv00, x1]
    }
}

/// Solves the N × N system A x = b held in registers (N small and known at compile time; used for
/// N = 3 with one right-hand side), or None if singular: the elimination of [`eliminate`] (partial
/// pivoting, multipliers l_ik = a_ik·(1/u_kk), trailing updates), the verdict of
/// [`factors_regular`] and the substitutions of [`forward_row`] and [`backward_row`], with every
/// index a compile-time constant. The pivot row of step k is brought to row k by compare-and-swap
/// against the rows below it in order (row i replaces row k when |a_ik| exceeds the current
/// |a_kk|), which selects the first row of largest |a_ik|, as [`eliminate`]; the other rows may end
/// in another order, which changes no row's arithmetic.
#[allow(clippy::eq_op, clippy::needless_range_loop)] // q − q is NaN exactly when q is not finite.
#[inline(always)]
fn solve_in_registers<const N: usize>(mut a: [[f64; N]; N], mut b: [f64; N]) -> Option<[f64; N]> {
    let mut inv = [0.0; N];
    for k in 0..N {
        for i in k + 1..N {
            if a[i][k].abs() > a[k][k].abs() {
                a.swap(i, k);
                b.swap(i, k);
            }
        }
        inv[k] = 1.0 / a[k][k];
        for i in k + 1..N {
            let l = a[i][k] * inv[k];
            for j in k + 1..N {
                a[i][j] -= l * a[k][j];
            }
            b[i] -= l * b[k];
        }
    }
    let mut q = -0.0;
    for k in 0..N {
        q += a[k][k] * inv[k];
    }
    if q - q != 0.0 {
        return None;
    }
    for i in (0..N).rev() {
        for k in i + 1..N {
            b[i] -= a[i][k] * b[k];
        }
        b[i] *= inv[i];
    }
    Some(b)
}

/// `$body` for `$k` = 0, 1, …, N − 1 with each `$k` a literal (N ≤ 12, a compile-time size), so that
/// the loops inside `$body` have compile-time trip counts.
macro_rules! unrolled {
    ($n:expr; $k:ident => $body:expr) => {
        unrolled!(@ $n; $k => $body; 0 1 2 3 4 5 6 7 8 9 10 11)
    };
    (@ $n:expr; $k:ident => $body:expr; $($lit:literal)*) => {
        $(
            if $lit < $n {
                let $k: usize = $lit;
                $body;
            }
        )*
    };
}

/// Step k of the elimination with partial pivoting on the n × n row-major `a`: pivot search in
/// column k, row swap, multipliers l_ik = a_ik/a_kk stored below the diagonal, and the update of
/// the trailing block. The pivot is not checked here: the pivot of step k stays at u_kk, so one
/// check of the diagonal of the finished factors ([`factors_regular`]) gives the verdict a check at
/// every step would. A non-finite entry off the pivots reaches a later pivot (through the
/// multipliers, the trailing updates and 0·∞ = NaN), and the solve checks its result as well.
/// The pivot row and the reciprocal 1/u_kk go to `piv[k]`, the latter for the check and for the
/// back substitutions.
#[inline(always)]
fn eliminate(a: &mut [f64], piv: &mut [Pivot], n: usize, k: usize) {
    let mut p = k;
    let mut best = a[k * n + k].abs();
    for i in k + 1..n {
        let v = a[i * n + k].abs();
        if v > best {
            best = v;
            p = i;
        }
    }
    if p != k {
        let (upper, lower) = a.split_at_mut(p * n);
        upper[k * n..(k + 1) * n].swap_with_slice(&mut lower[..n]);
    }
    let (top, bottom) = a.split_at_mut((k + 1) * n);
    let row_k = &top[k * n..(k + 1) * n];
    let inv = 1.0 / row_k[k];
    piv[k] = Pivot { row: p, inv };
    for row_i in bottom.chunks_exact_mut(n) {
        let l = row_i[k] * inv;
        row_i[k] = l;
        for (x, y) in row_i[k + 1..].iter_mut().zip(&row_k[k + 1..]) {
            *x -= l * y;
        }
    }
}

/// Whether the factors of [`eliminate`] are those of a regular matrix, from the pivots u_kk and
/// their reciprocals 1/u_kk: every q_k = u_kk · (1/u_kk) is ≈ 1 when u_kk is finite and invertible,
/// and NaN (u = 0: 0·∞; u = ±∞: ∞·0; u = NaN) or +∞ (|u| < 2⁻¹⁰²⁴, whose reciprocal overflows and
/// would make the substitution non-finite) otherwise; q_k ≥ 0 or NaN, so Σ_k q_k is finite exactly
/// when every q_k is (one product and one sum per pivot, one branch for all of them).
#[allow(clippy::eq_op)] // q − q is NaN exactly when q is not finite.
#[inline(always)]
fn factors_regular(a: &[f64], piv: &[Pivot], n: usize) -> bool {
    let mut q = -0.0;
    for k in 0..n {
        q += a[k * (n + 1)] * piv[k].inv;
    }
    q - q == 0.0
}

/// Forward substitution, row i of the m-column B: B_i −= Σ_{k<i} l_ik B_k.
#[inline(always)]
fn forward_row(lu: &[f64], b: &mut [f64], n: usize, m: usize, i: usize) {
    let (done, rest) = b.split_at_mut(i * m);
    let row_i = &mut rest[..m];
    for k in 0..i {
        let l = lu[i * n + k];
        for (x, y) in row_i.iter_mut().zip(&done[k * m..(k + 1) * m]) {
            *x -= l * y;
        }
    }
}

/// Back substitution, row i of the m-column B: B_i = (B_i − Σ_{k>i} u_ik B_k)·(1/u_ii), with the
/// reciprocal 1/u_ii of the factorisation (`piv`).
#[inline(always)]
fn backward_row(lu: &[f64], piv: &[Pivot], b: &mut [f64], n: usize, m: usize, i: usize) {
    let (head, tail) = b.split_at_mut((i + 1) * m);
    let row_i = &mut head[i * m..];
    for k in i + 1..n {
        let u = lu[i * n + k];
        for (x, y) in row_i.iter_mut().zip(&tail[(k - i - 1) * m..(k - i) * m]) {
            *x -= u * y;
        }
    }
    let inv = piv[i].inv;
    for x in row_i.iter_mut() {
        *x *= inv;
    }
}

/// Step k of a factorisation: the row swapped with row k, and 1/u_kk, the reciprocal pivot
/// (computed once by the factorisation, read by every solve); one buffer for both, one length check.
#[derive(Debug, Clone, Copy, Default)]
struct Pivot {
    row: usize,
    inv: f64,
}

/// LU factorisation with partial pivoting, P A = L U, in place.
#[derive(Debug, Clone)]
pub struct Lu {
    a: Mat,
    piv: Vec<Pivot>,
}

impl Lu {
    /// Buffers for n × n systems.
    pub fn new(n: usize) -> Self {
        Self { a: Mat::zeros(n, n), piv: vec![Pivot::default(); n] }
    }

    /// Loads m + shift·I into the factorisation buffer (the Sonine operators ν ± cζ⁽⁰⁾, γ − cζ⁽⁰⁾);
    /// `N` is the size when the caller knows it at compile time (0: any), as in [`with_size!`].
    #[inline(always)]
    pub fn load_shifted<const N: usize>(&mut self, m: &Mat, shift: f64) {
        let n = sized::<N>(self.a.rows);
        let a = &mut self.a.data[..n * n];
        a.copy_from_slice(&m.data[..n * n]);
        for i in 0..n {
            a[i * n + i] += shift;
        }
    }

    /// The matrix to factorise (fill it, then call [`Lu::factor`]).
    pub fn matrix(&mut self) -> &mut Mat {
        &mut self.a
    }

    /// Factorises the matrix held; a zero or non-finite pivot, or one whose reciprocal overflows
    /// (|u| < 2⁻¹⁰²⁴, which would make every substitution non-finite), is `Error::Singular`. `N` is the size
    /// when the caller knows it at compile time (0: any), as in [`Lu::load_shifted`]: the kernel is
    /// then called directly (for n ≤ 5 inlined into the caller: no call, no
    /// result through memory), without the dispatch on the run-time size.
    #[inline(always)]
    pub fn factor<const N: usize>(&mut self, system: &'static str) -> Result<(), Error> {
        debug_assert!(N == 0 || N == self.a.rows);
        match N {
            2 => self.factor_2x2(system),
            3..=5 => self.factor_inline::<N>(system),
            1..=12 => self.factor_sized::<N>(system),
            _ => with_lu_size!(self.a.rows, K => self.factor_sized::<K>(system)),
        }
    }

    /// [`Lu::factor`] for n = N known at compile time (N = 0: any n), so that the small systems
    /// run fully unrolled.
    #[inline(never)] // one small frame per size instead of one large frame for all
    fn factor_sized<const N: usize>(&mut self, system: &'static str) -> Result<(), Error> {
        self.factor_inline::<N>(system)
    }

    /// The body of [`Lu::factor_sized`], inlined into the callers of [`Lu::factor`] for n = 3, 4, 5.
    #[inline(always)]
    fn factor_inline<const N: usize>(&mut self, system: &'static str) -> Result<(), Error> {
        if N == 2 {
            return self.factor_2x2(system);
        }
        let n = sized::<N>(self.a.rows);
        if n == 0 {
            return Ok(());
        }
        let a = &mut self.a.data[..n * n];
        let piv = &mut self.piv[..n];
        if N == 0 {
            for k in 0..n - 1 {
                eliminate(a, piv, n, k);
            }
        } else {
            // Compile-time n: every step k is a literal, so every inner trip count is a constant.
            unrolled!(N.saturating_sub(1); k => eliminate(a, piv, N, k));
        }
        // The last step has no pivot choice and no rows below: u_nn as it stands, and its reciprocal.
        piv[n - 1] = Pivot { row: n - 1, inv: 1.0 / a[n * n - 1] };
        if factors_regular(a, piv, n) { Ok(()) } else { Err(Error::Singular { system }) }
    }

    /// Solves A X = B in place for every column of `b` (after [`Lu::factor`]), by row operations on
    /// contiguous rows of B; a non-finite result is `Error::Singular`. `N` as in [`Lu::factor`].
    #[inline(always)]
    pub fn solve<const N: usize>(&self, b: &mut Mat, system: &'static str) -> Result<(), Error> {
        self.substitute::<N>(b);
        self.check_solution(b, system)
    }

    /// The finiteness check of [`Lu::solve`] on the solution in `b`.
    #[inline(always)]
    fn check_solution(&self, b: &Mat, system: &'static str) -> Result<(), Error> {
        if all_finite(&b.data[..self.a.rows * b.cols]) { Ok(()) } else { Err(Error::Singular { system }) }
    }

    /// [`Lu::solve`] without the finiteness check of the result, for callers that check what they
    /// compute from it (the closure checks every output once, at the end). After a successful
    /// [`Lu::factor`] every pivot is finite and non-zero, so a non-finite X can only come from a
    /// non-finite B or from overflow, and it reaches the outputs.
    #[inline(always)]
    pub fn substitute<const N: usize>(&self, b: &mut Mat) {
        debug_assert!(N == 0 || N == self.a.rows);
        match N {
            2 => match b.cols {
                1 => self.solve_2x2::<1>(b),
                2 => self.solve_2x2::<2>(b),
                3 => self.solve_2x2::<3>(b),
                _ => self.solve_2x2::<0>(b),
            },
            1..=12 => self.solve_columns::<N>(b),
            _ => with_lu_size!(self.a.rows, K => self.solve_columns::<K>(b)),
        }
    }

    /// [`Lu::factor`], then [`Lu::substitute`] into `b`, for a system solved once (its factors not
    /// needed afterwards): same verdict and same bits. For n = 2 with one right-hand side the
    /// factors of [`Lu2`] stay in registers (nothing stored, nothing loaded back), for n = 3 the
    /// whole solve ([`solve_in_registers`]: the same arithmetic; the order of the rows after the
    /// pivot may differ, which matters only for a later exact tie of pivot candidates); the matrix
    /// held is then left unfactorised.
    #[inline(always)]
    pub fn factor_substitute<const N: usize>(&mut self, b: &mut Mat, system: &'static str) -> Result<(), Error> {
        if N == 2 && b.cols == 1 {
            let a: [f64; 4] = self.a.data[..4].try_into().expect("2 × 2");
            let f = Lu2::factor(a).ok_or(Error::Singular { system })?;
            let x: &mut [f64; 2] = (&mut b.data[..2]).try_into().expect("2 × 1");
            *x = f.solve(*x);
            return Ok(());
        }
        if N == 3 && b.cols == 1 {
            let d = &self.a.data[..9];
            let a = [[d[0], d[1], d[2]], [d[3], d[4], d[5]], [d[6], d[7], d[8]]];
            let x: &mut [f64; 3] = (&mut b.data[..3]).try_into().expect("3 × 1");
            *x = solve_in_registers(a, *x).ok_or(Error::Singular { system })?;
            return Ok(());
        }
        self.factor::<N>(system)?;
        self.substitute::<N>(b);
        Ok(())
    }

    /// [`Lu::factor`] for the (S − 1) × (S − 1) systems of an S-species kernel (S as in
    /// [`with_size!`], 0: any), the size passed on at compile time.
    #[inline(always)]
    pub fn factor_reduced<const S: usize>(&mut self, system: &'static str) -> Result<(), Error> {
        with_reduced_size!(S, K => self.factor::<K>(system))
    }

    /// [`Lu::load_shifted`] for the (S − 1) × (S − 1) systems, as [`Lu::factor_reduced`].
    #[inline(always)]
    pub fn load_shifted_reduced<const S: usize>(&mut self, m: &Mat, shift: f64) {
        with_reduced_size!(S, K => self.load_shifted::<K>(m, shift))
    }

    /// [`Lu::solve`] for the (S − 1) × (S − 1) systems, as [`Lu::factor_reduced`].
    #[inline(always)]
    pub fn solve_reduced<const S: usize>(&self, b: &mut Mat, system: &'static str) -> Result<(), Error> {
        self.substitute_reduced::<S>(b);
        self.check_solution(b, system)
    }

    /// [`Lu::substitute`] for the (S − 1) × (S − 1) systems, as [`Lu::factor_reduced`].
    #[inline(always)]
    pub fn substitute_reduced<const S: usize>(&self, b: &mut Mat) {
        with_reduced_size!(S, K => self.substitute::<K>(b))
    }

    /// [`Lu::substitute`] for n = N (0: any) and the common column counts at compile time: 1, n, and
    /// n + 1 (the s columns of a reduced (s−1) × (s−1) system of an s-species mixture, s ≤ 12).
    #[inline(always)]
    fn solve_columns<const N: usize>(&self, b: &mut Mat) {
        match b.cols {
            1 => self.solve_sized::<N, 1>(b),
            m if m == N => self.solve_sized::<N, N>(b),
            m if N > 0 && m == N + 1 => match N {
                1 => self.solve_sized::<1, 2>(b),
                2 => self.solve_sized::<2, 3>(b),
                3 => self.solve_sized::<3, 4>(b),
                4 => self.solve_sized::<4, 5>(b),
                5 => self.solve_sized::<5, 6>(b),
                6 => self.solve_sized::<6, 7>(b),
                7 => self.solve_sized::<7, 8>(b),
                8 => self.solve_sized::<8, 9>(b),
                9 => self.solve_sized::<9, 10>(b),
                10 => self.solve_sized::<10, 11>(b),
                11 => self.solve_sized::<11, 12>(b),
                _ => self.solve_sized::<N, 0>(b),
            },
            _ => self.solve_sized::<N, 0>(b),
        }
    }

    /// [`Lu::substitute`] for n = N and m = M right-hand sides known at compile time (0: any),
    /// inlined into the caller for n = 3, 4, 5.
    #[inline(always)]
    fn solve_sized<const N: usize, const M: usize>(&self, b: &mut Mat) {
        if (3..=5).contains(&N) { self.solve_inline::<N, M>(b) } else { self.solve_outlined::<N, M>(b) }
    }

    /// [`Lu::solve_inline`] as a call (one frame per size), for n ∉ 3..=5.
    #[inline(never)]
    fn solve_outlined<const N: usize, const M: usize>(&self, b: &mut Mat) {
        self.solve_inline::<N, M>(b)
    }

    /// The body of [`Lu::solve_sized`].
    #[inline(always)]
    fn solve_inline<const N: usize, const M: usize>(&self, b: &mut Mat) {
        if N == 2 {
            return self.solve_2x2::<M>(b);
        }
        let n = sized::<N>(self.a.rows);
        let m = sized::<M>(b.cols);
        let lu = &self.a.data[..n * n];
        let piv = &self.piv[..n];
        let bd = &mut b.data[..n * m];
        for (k, &Pivot { row: p, .. }) in piv.iter().enumerate() {
            if p != k {
                for j in 0..m {
                    bd.swap(k * m + j, p * m + j);
                }
            }
        }
        if N == 0 {
            (1..n).for_each(|i| forward_row(lu, bd, n, m, i));
            (0..n).rev().for_each(|i| backward_row(lu, piv, bd, n, m, i));
        } else {
            unrolled!(N; i => forward_row(lu, bd, N, m, i));
            unrolled!(N; i => backward_row(lu, piv, bd, N, m, N - 1 - i));
        }
    }

    /// [`Lu::factor`] for n = 2 (the binary mixtures' systems): the elimination of [`Lu2::factor`],
    /// its factors stored in the n × n layout (l below the diagonal) with the pivot rows and
    /// reciprocal pivots.
    #[inline(always)]
    fn factor_2x2(&mut self, system: &'static str) -> Result<(), Error> {
        let a: &mut [f64; 4] = (&mut self.a.data[..4]).try_into().expect("2 × 2");
        let f = Lu2::factor(*a).ok_or(Error::Singular { system })?;
        *a = [f.u00, f.u01, f.l, f.u11];
        let piv: &mut [Pivot; 2] = (&mut self.piv[..2]).try_into().expect("2 pivots");
        *piv = [Pivot { row: usize::from(f.swap), inv: f.inv00 }, Pivot { row: 1, inv: f.inv11 }];
        Ok(())
    }

    /// [`Lu::substitute`] for n = 2 and M right-hand sides (0: any): swap, y_1 = b_1 − l b_0,
    /// x_1 = y_1·(1/u_11), x_0 = (b_0 − u_01 x_1)·(1/u_00), with the reciprocals of [`Lu::factor_2x2`].
    #[inline(always)]
    fn solve_2x2<const M: usize>(&self, b: &mut Mat) {
        let m = sized::<M>(b.cols);
        let lu: &[f64; 4] = self.a.data[..4].try_into().expect("2 × 2");
        let (u01, l) = (lu[1], lu[2]);
        let [p0, p1]: [Pivot; 2] = self.piv[..2].try_into().expect("2 pivots");
        let (b0, b1) = b.data[..2 * m].split_at_mut(m);
        if p0.row == 1 {
            b0.swap_with_slice(b1);
        }
        let (inv00, inv11) = (p0.inv, p1.inv);
        for (x0, x1) in b0.iter_mut().zip(b1.iter_mut()) {
            *x1 = (*x1 - l * *x0) * inv11;
            *x0 = (*x0 - u01 * *x1) * inv00;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_with_pivoting() {
        let n = 4;
        let a = Mat {
            rows: n,
            cols: n,
            data: vec![0.0, 2.0, 1.0, 3.0, 1.0, 1.0, 0.0, 2.0, 4.0, 0.5, 2.0, 1.0, 2.0, 3.0, 1.0, 0.0],
        };
        let x = Mat { rows: n, cols: 2, data: vec![1.0, -1.0, 2.0, 0.5, -3.0, 2.0, 0.25, 1.0] };
        let mut b = Mat::zeros(n, 2);
        b.set_with(|i, c| (0..n).map(|k| a[(i, k)] * x[(k, c)]).sum());
        let mut lu = Lu::new(n);
        lu.matrix().clone_from(&a);
        lu.factor::<0>("test").unwrap();
        lu.solve::<0>(&mut b, "test").unwrap();
        for (g, e) in b.data.iter().zip(&x.data) {
            assert!((g - e).abs() < 1e-14, "{g} vs {e}");
        }
    }

    /// Every way a factorisation can fail is caught by the one check of the finished factors: a zero
    /// column at the first, a middle or the last step, a NaN or an infinite entry, at a compile-time
    /// and at a run-time size.
    #[test]
    fn singular_and_non_finite_factors_are_errors() {
        let n = 4;
        let regular = |i: usize, j: usize| if i == j { 4.0 } else { 1.0 / (1.0 + (i + 2 * j) as f64) };
        let mut cases: Vec<Mat> = Vec::new();
        for col in 0..n {
            let mut a = Mat::zeros(n, n);
            a.set_with(|i, j| if j == col { 0.0 } else { regular(i, j) });
            cases.push(a);
        }
        // Rank-deficient without a zero column: row 3 = row 0 + row 1.
        let mut dependent = Mat::zeros(n, n);
        dependent.set_with(|i, j| if i == 3 { regular(0, j) + regular(1, j) } else { regular(i, j) });
        cases.push(dependent);
        for bad in [f64::NAN, f64::INFINITY] {
            let mut a = Mat::zeros(n, n);
            a.set_with(|i, j| if (i, j) == (2, 1) { bad } else { regular(i, j) });
            cases.push(a);
        }
        for a in &cases {
            let mut lu = Lu::new(n);
            lu.matrix().clone_from(a);
            let compile_time = lu.factor::<4>("x");
            lu.matrix().clone_from(a);
            let run_time = lu.factor::<0>("x");
            for result in [compile_time, run_time] {
                match result {
                    Err(Error::Singular { system: "x" }) => {}
                    // Exact rank deficiency may round to a tiny non-zero pivot; the solve is then
                    // the caller's to judge, but the factors must at least be finite.
                    Ok(()) if a == &cases[n] => assert!(all_finite(lu.a.as_slice())),
                    other => panic!("{other:?} for {a:?}"),
                }
            }
        }
        let mut ok = Mat::zeros(n, n);
        ok.set_with(regular);
        let mut lu = Lu::new(n);
        lu.matrix().clone_from(&ok);
        assert!(lu.factor::<4>("x").is_ok());
    }

    /// The 3 × 3 register solve of `factor_substitute` gives the bits of `factor` + `substitute` (the
    /// stored factors) and the same verdicts, with pivoting at both steps, ties, and singular or
    /// non-finite matrices.
    #[test]
    fn register_solve_matches_stored_factors() {
        let rows: [[f64; 9]; 7] = [
            [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 4.0, 0.5, 2.0],
            [1e-3, 2.0, 1.0, 3.0, 1e-9, 7.0, -4.0, 0.5, 2.0],
            [2.0, 1.0, 1.0, -2.0, 3.0, 1.0, 2.0, 3.0, 5.0],
            [1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 1.0, 0.0, 1.0],
            [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0],
            [1.0, 2.0, 3.0, 4.0, f64::NAN, 6.0, 7.0, 8.0, 10.0],
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, f64::INFINITY],
        ];
        let rhs = [1.0, -2.5, 0.75];
        for data in rows {
            let a = Mat { rows: 3, cols: 3, data: data.to_vec() };
            let mut stored = Lu::new(3);
            stored.matrix().clone_from(&a);
            let mut x_stored = Mat { rows: 3, cols: 1, data: rhs.to_vec() };
            let verdict = stored.factor::<3>("x").map(|()| stored.substitute::<3>(&mut x_stored));
            let mut registers = Lu::new(3);
            registers.matrix().clone_from(&a);
            let mut x = Mat { rows: 3, cols: 1, data: rhs.to_vec() };
            let result = registers.factor_substitute::<3>(&mut x, "x");
            assert_eq!(result.is_ok(), verdict.is_ok(), "{data:?}");
            if result.is_ok() {
                let bits = |m: &Mat| m.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&x), bits(&x_stored), "{data:?}");
            }
        }
    }

    #[test]
    fn singular_matrix_is_an_error() {
        let mut lu = Lu::new(2);
        lu.matrix().set_with(|i, _| i as f64);
        assert!(matches!(lu.factor::<0>("x"), Err(Error::Singular { system: "x" })));
    }
}
