//! Exact rational-function algebra in `s` whose coefficients are polynomials, with rational
//! coefficients, in "atoms": the declared parameters and opaque calls such as `sqrt(k1*k2)`.
//!
//! The representation is canonical (sorted monomials, reduced fractions), so a coefficient that
//! cancels symbolically (`k - k`) is recognised as zero and the degrees — hence the filter order —
//! are known at compile time.

use std::collections::BTreeMap;

/// An exact rational number n/d with d > 0 and gcd(n, d) = 1.
#[derive(Clone, Copy, PartialEq, Eq, Debug, PartialOrd, Ord)]
pub struct Q {
    n: i128,
    d: i128,
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

impl Q {
    pub const ONE: Q = Q { n: 1, d: 1 };

    pub fn new(n: i128, d: i128) -> Option<Q> {
        if d == 0 {
            return None;
        }
        let g = gcd(n, d).max(1);
        let (mut n, mut d) = (n / g, d / g);
        if d < 0 {
            n = n.checked_neg()?;
            d = d.checked_neg()?;
        }
        Some(Q { n, d })
    }

    /// Parses `123`, `0.25`, `1e-3`, `2.5E+2` exactly.
    pub fn from_decimal(s: &str) -> Option<Q> {
        let s = s.replace('_', "");
        let (mantissa, exp) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], s[i + 1..].parse::<i32>().ok()?),
            None => (&s[..], 0),
        };
        let (int_part, frac_part) = match mantissa.find('.') {
            Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
            None => (mantissa, ""),
        };
        let digits = format!("{int_part}{frac_part}");
        let n: i128 = if digits.is_empty() {
            0
        } else {
            digits.parse().ok()?
        };
        let scale = exp - frac_part.len() as i32;
        let pow10 = |k: u32| 10i128.checked_pow(k);
        if scale >= 0 {
            Q::new(n.checked_mul(pow10(scale as u32)?)?, 1)
        } else {
            Q::new(n, pow10((-scale) as u32)?)
        }
    }

    pub fn is_zero(self) -> bool {
        self.n == 0
    }

    pub fn add(self, o: Q) -> Option<Q> {
        let n = self
            .n
            .checked_mul(o.d)?
            .checked_add(o.n.checked_mul(self.d)?)?;
        Q::new(n, self.d.checked_mul(o.d)?)
    }

    pub fn mul(self, o: Q) -> Option<Q> {
        Q::new(self.n.checked_mul(o.n)?, self.d.checked_mul(o.d)?)
    }

    pub fn neg(self) -> Q {
        Q {
            n: -self.n,
            d: self.d,
        }
    }

    pub fn to_f64(self) -> f64 {
        self.n as f64 / self.d as f64
    }

    pub fn is_integer(self) -> bool {
        self.d == 1
    }

    pub fn is_one(self) -> bool {
        self.n == 1 && self.d == 1
    }
}

impl std::fmt::Display for Q {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.d == 1 {
            write!(f, "{}", self.n)
        } else {
            write!(f, "{}/{}", self.n, self.d)
        }
    }
}

/// The arithmetic overflowed the exact 128-bit rationals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Overflow;

type R<T> = Result<T, Overflow>;

/// A product of atoms with positive exponents, sorted by atom index.
pub type Monomial = Vec<(usize, u32)>;

/// A polynomial in the atoms with rational coefficients; no zero entries.
#[derive(Clone, PartialEq, Eq, Debug, Default, PartialOrd, Ord)]
pub struct Coef(pub BTreeMap<Monomial, Q>);

impl Coef {
    pub fn constant(q: Q) -> Coef {
        let mut m = BTreeMap::new();
        if !q.is_zero() {
            m.insert(Vec::new(), q);
        }
        Coef(m)
    }

    pub fn atom(index: usize) -> Coef {
        let mut m = BTreeMap::new();
        m.insert(vec![(index, 1)], Q::ONE);
        Coef(m)
    }

    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    pub fn add(&self, o: &Coef) -> R<Coef> {
        let mut out = self.0.clone();
        for (m, q) in &o.0 {
            let v = match out.get(m) {
                Some(p) => p.add(*q).ok_or(Overflow)?,
                None => *q,
            };
            if v.is_zero() {
                out.remove(m);
            } else {
                out.insert(m.clone(), v);
            }
        }
        Ok(Coef(out))
    }

    pub fn neg(&self) -> Coef {
        Coef(self.0.iter().map(|(m, q)| (m.clone(), q.neg())).collect())
    }

    pub fn mul(&self, o: &Coef) -> R<Coef> {
        let mut acc = Coef::default();
        for (m1, q1) in &self.0 {
            for (m2, q2) in &o.0 {
                let mut term = BTreeMap::new();
                term.insert(mul_monomials(m1, m2), q1.mul(*q2).ok_or(Overflow)?);
                acc = acc.add(&Coef(term))?;
            }
        }
        Ok(acc)
    }
}

fn mul_monomials(a: &Monomial, b: &Monomial) -> Monomial {
    let mut map: BTreeMap<usize, u32> = a.iter().copied().collect();
    for &(i, e) in b {
        *map.entry(i).or_insert(0) += e;
    }
    map.into_iter().collect()
}

/// A polynomial in s, ascending powers, no trailing zero coefficient (the zero polynomial is empty).
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Poly(pub Vec<Coef>);

impl Poly {
    pub fn constant(c: Coef) -> Poly {
        Poly(vec![c]).trimmed()
    }

    pub fn s() -> Poly {
        Poly(vec![Coef::default(), Coef::constant(Q::ONE)])
    }

    fn trimmed(mut self) -> Poly {
        while self.0.last().is_some_and(Coef::is_zero) {
            self.0.pop();
        }
        self
    }

    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    /// Degree in s; `None` for the zero polynomial.
    pub fn degree(&self) -> Option<usize> {
        self.0.len().checked_sub(1)
    }

    /// The coefficient of s^k (zero beyond the degree).
    pub fn coef(&self, k: usize) -> Coef {
        self.0.get(k).cloned().unwrap_or_default()
    }

    pub fn add(&self, o: &Poly) -> R<Poly> {
        let n = self.0.len().max(o.0.len());
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            out.push(self.coef(k).add(&o.coef(k))?);
        }
        Ok(Poly(out).trimmed())
    }

    pub fn neg(&self) -> Poly {
        Poly(self.0.iter().map(Coef::neg).collect())
    }

    pub fn mul(&self, o: &Poly) -> R<Poly> {
        if self.is_zero() || o.is_zero() {
            return Ok(Poly::default());
        }
        let mut out = vec![Coef::default(); self.0.len() + o.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in o.0.iter().enumerate() {
                out[i + j] = out[i + j].add(&a.mul(b)?)?;
            }
        }
        Ok(Poly(out).trimmed())
    }

    pub fn scale(&self, c: &Coef) -> R<Poly> {
        self.mul(&Poly::constant(c.clone()))
    }

    /// Multiplies by s^k.
    pub fn shift(&self, k: usize) -> Poly {
        if self.is_zero() {
            return Poly::default();
        }
        let mut out = vec![Coef::default(); k];
        out.extend(self.0.iter().cloned());
        Poly(out)
    }

    /// Number of leading zero coefficients (the multiplicity of the root s = 0).
    fn zero_root_multiplicity(&self) -> usize {
        self.0.iter().take_while(|c| c.is_zero()).count()
    }

    fn unshift(&self, k: usize) -> Poly {
        Poly(self.0[k.min(self.0.len())..].to_vec())
    }
}

/// num(s) / den(s), den never the zero polynomial.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Ratio {
    pub num: Poly,
    pub den: Poly,
}

impl Ratio {
    pub fn constant(c: Coef) -> Ratio {
        Ratio {
            num: Poly::constant(c),
            den: Poly::constant(Coef::constant(Q::ONE)),
        }
    }

    pub fn s() -> Ratio {
        Ratio {
            num: Poly::s(),
            den: Poly::constant(Coef::constant(Q::ONE)),
        }
    }

    /// Does s appear (a numerator or denominator of positive degree)?
    pub fn has_s(&self) -> bool {
        self.num.degree().unwrap_or(0) > 0 || self.den.degree().unwrap_or(0) > 0
    }

    /// Cancels common factors s^k; a zero numerator gets the denominator 1.
    fn reduced(self) -> Ratio {
        if self.num.is_zero() {
            return Ratio::constant(Coef::default());
        }
        let k = self
            .num
            .zero_root_multiplicity()
            .min(self.den.zero_root_multiplicity());
        Ratio {
            num: self.num.unshift(k),
            den: self.den.unshift(k),
        }
    }

    pub fn add(&self, o: &Ratio) -> R<Ratio> {
        if self.den == o.den {
            return Ok(Ratio {
                num: self.num.add(&o.num)?,
                den: self.den.clone(),
            }
            .reduced());
        }
        Ok(Ratio {
            num: self.num.mul(&o.den)?.add(&o.num.mul(&self.den)?)?,
            den: self.den.mul(&o.den)?,
        }
        .reduced())
    }

    pub fn neg(&self) -> Ratio {
        Ratio {
            num: self.num.neg(),
            den: self.den.clone(),
        }
    }

    pub fn sub(&self, o: &Ratio) -> R<Ratio> {
        self.add(&o.neg())
    }

    pub fn mul(&self, o: &Ratio) -> R<Ratio> {
        Ok(Ratio {
            num: self.num.mul(&o.num)?,
            den: self.den.mul(&o.den)?,
        }
        .reduced())
    }

    /// `None` when `o` is identically zero.
    pub fn div(&self, o: &Ratio) -> R<Option<Ratio>> {
        if o.num.is_zero() {
            return Ok(None);
        }
        Ok(Some(
            Ratio {
                num: self.num.mul(&o.den)?,
                den: self.den.mul(&o.num)?,
            }
            .reduced(),
        ))
    }

    /// Integer power; `None` for a negative power of zero.
    pub fn pow(&self, e: i64) -> R<Option<Ratio>> {
        let one = Ratio::constant(Coef::constant(Q::ONE));
        let mut acc = one.clone();
        for _ in 0..e.unsigned_abs() {
            acc = acc.mul(self)?;
        }
        if e < 0 {
            return one.div(&acc);
        }
        Ok(Some(acc))
    }
}

/// The numerator of the ḟ counterpart s·F(s) − f(0⁺) over the denominator lead·den, for a
/// strictly proper F = num/den of order n (Eq. 10): s·num·lead − num_{n−1}·den, whose s^n
/// coefficient cancels exactly.
pub fn derivative_numerator(num: &Poly, den: &Poly) -> R<Poly> {
    let n = den.degree().unwrap_or(0);
    let lead = den.coef(n);
    let f0_num = num.coef(n.saturating_sub(1));
    num.shift(1).scale(&lead)?.add(&den.scale(&f0_num)?.neg())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k(i: usize) -> Ratio {
        Ratio::constant(Coef::atom(i))
    }

    #[test]
    fn decimal_literals_are_exact() {
        assert_eq!(Q::from_decimal("0.25"), Q::new(1, 4));
        assert_eq!(Q::from_decimal("1e-3"), Q::new(1, 1000));
        assert_eq!(Q::from_decimal("2.5E+2"), Q::new(250, 1));
        assert_eq!(Q::from_decimal("1_000"), Q::new(1000, 1));
    }

    /// K1/(s+K1) · s/(s+K2) = K1 s / (s² + (K1+K2) s + K1 K2): Eq. 21 = Eq. 23.
    #[test]
    fn bandpass_product_is_eq_23() {
        let s = Ratio::s();
        let lp = k(0).div(&s.add(&k(0)).unwrap()).unwrap().unwrap();
        let hp = s.div(&s.add(&k(1)).unwrap()).unwrap().unwrap();
        let bp = lp.mul(&hp).unwrap();
        assert_eq!(bp.num.degree(), Some(1));
        assert_eq!(bp.den.degree(), Some(2));
        assert_eq!(bp.num.coef(1), Coef::atom(0));
        assert!(bp.num.coef(0).is_zero());
        assert_eq!(bp.den.coef(1), Coef::atom(0).add(&Coef::atom(1)).unwrap());
        assert_eq!(bp.den.coef(0), Coef::atom(0).mul(&Coef::atom(1)).unwrap());
    }

    /// The counterpart of K/(s+K) is −K²/(s+K) (Eq. 20).
    #[test]
    fn lowpass_derivative_is_eq_20() {
        let s = Ratio::s();
        let lp = k(0).div(&s.add(&k(0)).unwrap()).unwrap().unwrap();
        let d = derivative_numerator(&lp.num, &lp.den).unwrap();
        assert_eq!(d.degree(), Some(0));
        assert_eq!(d.coef(0), Coef::atom(0).mul(&Coef::atom(0)).unwrap().neg());
    }

    #[test]
    fn symbolic_cancellation_and_common_s_factors() {
        let s = Ratio::s();
        // (k - k) s + 1 has degree 0.
        let z = k(0)
            .sub(&k(0))
            .unwrap()
            .mul(&s)
            .unwrap()
            .add(&Ratio::constant(Coef::constant(Q::ONE)))
            .unwrap();
        assert!(!z.has_s());
        // s / (s (s + k)) = 1 / (s + k)
        let r = s
            .div(&s.mul(&s.add(&k(0)).unwrap()).unwrap())
            .unwrap()
            .unwrap();
        assert_eq!(r.den.degree(), Some(1));
        assert_eq!(r.num.degree(), Some(0));
        // s^-2 · s^2 = 1
        let p = s
            .pow(-2)
            .unwrap()
            .unwrap()
            .mul(&s.pow(2).unwrap().unwrap())
            .unwrap();
        assert!(!p.has_s());
    }
}
