//! Builds the rational function of a declaration and checks it, reporting every mistake with a
//! span on the offending tokens and a message that says what to write instead.

use proc_macro2::{Span, TokenStream};
use quote::quote;
use syn::Ident;

use crate::ast::{Declaration, Kind, Node, Op};
use crate::design;
use crate::rational::{derivative_numerator, Coef, Overflow, Poly, Ratio, Q};

/// Functions allowed on parameter-only expressions, with the method of the scalar they become.
pub const FUNCTIONS: &[&str] = &["sqrt", "exp", "ln", "sin", "cos", "tan"];

/// An opaque factor of the coefficients.
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Atom {
    /// The i-th declared parameter.
    Param(usize),
    /// `func(num / den)` of a parameter-only expression.
    Call {
        func: &'static str,
        num: Coef,
        den: Coef,
    },
    /// A number computed at compile time by a design function (its `f64` bits): the
    /// coefficients of the designs are irrational, so they cannot be exact rationals.
    Const(u64),
    /// The value `num / den` of a parameter-only expression, kept as one factor so that its
    /// powers are not expanded (the band-pass width w2 − w1 raised to the n-th power would lose
    /// precision to cancellation if expanded into monomials of w1 and w2).
    Value { num: Coef, den: Coef },
}

/// A checked declaration: F(s) = num/den of order `order`, with optional feedthrough.
pub struct Analysed {
    pub order: usize,
    pub num: Poly,
    pub den: Poly,
    /// Numerator degree equals the denominator degree (allowed only with `#[biproper]`).
    pub biproper: bool,
    /// Numerator of s·F − f(0⁺) over `lead · den` (strictly proper declarations only).
    pub derivative_num: Option<Poly>,
    pub atoms: Vec<Atom>,
}

/// A span covering `start ..= end` (rendered as a range by rustc).
pub fn spanned_error(start: Span, end: Span, msg: impl std::fmt::Display) -> syn::Error {
    let a = Ident::new("a", start);
    let b = Ident::new("b", end);
    let tokens: TokenStream = quote!(#a #b);
    syn::Error::new_spanned(tokens, msg)
}

fn node_error(node: &Node, msg: impl std::fmt::Display) -> syn::Error {
    spanned_error(node.start, node.end, msg)
}

struct Ctx<'a> {
    params: &'a [Ident],
    atoms: Vec<Atom>,
    errors: Vec<syn::Error>,
    /// Inside a denominator (the right of `/` or a negative power), where a design function
    /// is refused: 1/F of a filter is not a filter.
    in_denominator: bool,
}

impl Ctx<'_> {
    fn intern(&mut self, atom: Atom) -> usize {
        if let Some(i) = self.atoms.iter().position(|a| *a == atom) {
            return i;
        }
        self.atoms.push(atom);
        self.atoms.len() - 1
    }

    fn one() -> Ratio {
        Ratio::constant(Coef::constant(Q::ONE))
    }

    fn overflow(&mut self, node: &Node, r: Result<Ratio, Overflow>) -> Ratio {
        r.unwrap_or_else(|_| {
            self.errors.push(node_error(
                node,
                "the exact coefficient arithmetic overflowed here: simplify the expression",
            ));
            Self::one()
        })
    }

    /// Evaluates a node; on a mistake records an error and continues with 1, so that one
    /// declaration reports all its mistakes at once.
    fn eval(&mut self, node: &Node) -> Ratio {
        match &node.kind {
            Kind::Num(q) => Ratio::constant(Coef::constant(*q)),
            Kind::Var(ident) => {
                if ident == "s" {
                    return Ratio::s();
                }
                match self.params.iter().position(|p| p == ident) {
                    Some(i) => {
                        let a = self.intern(Atom::Param(i));
                        Ratio::constant(Coef::atom(a))
                    }
                    None => {
                        let declared = if self.params.is_empty() {
                            "no parameters are declared".to_string()
                        } else {
                            let mut names: Vec<String> = Vec::new();
                            for p in self.params {
                                let n = format!("`{p}`");
                                if !names.contains(&n) {
                                    names.push(n);
                                }
                            }
                            format!("declared parameters: {}", names.join(", "))
                        };
                        self.errors.push(syn::Error::new(
                            ident.span(),
                            format!(
                                "unknown identifier `{ident}`: use `s` or a parameter declared in `{{ … }}` ({declared})"
                            ),
                        ));
                        Self::one()
                    }
                }
            }
            Kind::Neg(inner) => self.eval(inner).neg(),
            Kind::Bin(op, lhs, rhs) => {
                let a = self.eval(lhs);
                let outer = self.in_denominator;
                self.in_denominator |= *op == Op::Div;
                let b = self.eval(rhs);
                self.in_denominator = outer;
                match op {
                    Op::Add => {
                        let r = a.add(&b);
                        self.overflow(node, r)
                    }
                    Op::Sub => {
                        let r = a.sub(&b);
                        self.overflow(node, r)
                    }
                    Op::Mul => {
                        let r = a.mul(&b);
                        self.overflow(node, r)
                    }
                    Op::Div => match a.div(&b) {
                        Ok(Some(r)) => r,
                        Ok(None) => {
                            self.errors.push(node_error(
                                rhs,
                                "division by an expression that is identically zero",
                            ));
                            Self::one()
                        }
                        Err(e) => self.overflow(node, Err(e)),
                    },
                }
            }
            Kind::Pow(base, e, span) => {
                let outer = self.in_denominator;
                self.in_denominator |= *e < 0;
                let b = self.eval(base);
                self.in_denominator = outer;
                if *e < 0 && b.has_s() {
                    self.errors.push(syn::Error::new(
                        *span,
                        "negative power of an expression in s: write it as a division, e.g. `k / s^2` instead of `k * s^-2`",
                    ));
                    return Self::one();
                }
                if e.unsigned_abs() > 32 {
                    self.errors.push(syn::Error::new(
                        *span,
                        "exponents above 32 are not supported",
                    ));
                    return Self::one();
                }
                match b.pow(*e) {
                    Ok(Some(r)) => r,
                    Ok(None) => {
                        self.errors.push(node_error(base, "negative power of zero"));
                        Self::one()
                    }
                    Err(e) => self.overflow(node, Err(e)),
                }
            }
            Kind::Call(func, args) if design_function(func).is_some() => {
                self.design(node, func, args)
            }
            Kind::Call(func, args) => {
                let Some(name) = FUNCTIONS.iter().copied().find(|f| func == f) else {
                    self.errors.push(syn::Error::new(
                        func.span(),
                        format!(
                            "unknown function `{func}`: allowed are {} on parameter expressions, and the designs {}",
                            FUNCTIONS.join(", "),
                            DESIGNS.join(", ")
                        ),
                    ));
                    return Self::one();
                };
                if args.len() != 1 {
                    self.errors.push(node_error(
                        node,
                        format!("`{name}` takes exactly one argument"),
                    ));
                    return Self::one();
                }
                let arg = self.eval(&args[0]);
                if arg.has_s() {
                    let at = first_s(&args[0]).unwrap_or(&args[0]);
                    self.errors.push(node_error(
                        at,
                        format!(
                            "`s` inside `{name}(…)`: F(s) must be rational in s; functions may only take parameter expressions"
                        ),
                    ));
                    return Self::one();
                }
                let a = self.intern(Atom::Call {
                    func: name,
                    num: arg.num.coef(0),
                    den: arg.den.coef(0),
                });
                Ratio::constant(Coef::atom(a))
            }
        }
    }
}

fn first_s(node: &Node) -> Option<&Node> {
    match &node.kind {
        Kind::Var(i) if i == "s" => Some(node),
        Kind::Num(_) | Kind::Var(_) => None,
        Kind::Neg(a) | Kind::Pow(a, _, _) => first_s(a),
        Kind::Bin(_, a, b) => first_s(a).or_else(|| first_s(b)),
        Kind::Call(_, args) => args.iter().find_map(first_s),
    }
}

/// The design functions (`crate::design`), usable as a whole body or as a factor.
pub const DESIGNS: &[&str] = &[
    "butterworth",
    "bessel",
    "chebyshev1",
    "butterworth_bandpass",
];

#[derive(Clone, Copy, PartialEq, Eq)]
enum Design {
    Butterworth,
    Bessel,
    Chebyshev1,
    ButterworthBandpass,
}

impl Design {
    /// Arguments: the order, the ripple for Chebyshev, then the frequencies.
    fn arity(self) -> usize {
        match self {
            Design::Butterworth | Design::Bessel => 2,
            Design::Chebyshev1 | Design::ButterworthBandpass => 3,
        }
    }

    /// How many of the arguments (the last ones) are frequencies.
    fn frequencies(self) -> usize {
        if self == Design::ButterworthBandpass {
            2
        } else {
            1
        }
    }

    fn signature(self) -> &'static str {
        match self {
            Design::Butterworth => "butterworth(n, wc)",
            Design::Bessel => "bessel(n, wc)",
            Design::Chebyshev1 => "chebyshev1(n, rp_db, wc)",
            Design::ButterworthBandpass => "butterworth_bandpass(n, w1, w2)",
        }
    }
}

fn design_function(func: &Ident) -> Option<Design> {
    Some(match func.to_string().as_str() {
        "butterworth" => Design::Butterworth,
        "bessel" => Design::Bessel,
        "chebyshev1" => Design::Chebyshev1,
        "butterworth_bandpass" => Design::ButterworthBandpass,
        _ => return None,
    })
}

impl Ctx<'_> {
    /// A compile-time number as a coefficient: exact when it is 1, else an opaque constant.
    fn number(&mut self, x: f64) -> Ratio {
        if x == 1.0 {
            return Self::one();
        }
        let a = self.intern(Atom::Const(x.to_bits()));
        Ratio::constant(Coef::atom(a))
    }

    /// A parameter expression kept as one factor unless it already is one (a number, a
    /// parameter or a monomial), so that its powers stay products.
    fn factor(&mut self, r: Ratio) -> Ratio {
        let num = r.num.coef(0);
        let den = r.den.coef(0);
        if den == Coef::constant(Q::ONE) && num.0.len() <= 1 {
            return r;
        }
        let a = self.intern(Atom::Value { num, den });
        Ratio::constant(Coef::atom(a))
    }

    fn design_order(&mut self, d: Design, arg: &Node) -> Option<usize> {
        let msg = format!(
            "the order n of `{}` must be an integer literal from 1 to {}: it is the filter's order, a compile-time constant",
            d.signature(),
            design::MAX_ORDER
        );
        match &arg.kind {
            Kind::Num(q) if q.is_integer() => {
                let n = q.to_f64();
                if n < 1.0 {
                    self.errors
                        .push(node_error(arg, format!("order {n} is not a filter: {msg}")));
                    None
                } else if n > design::MAX_ORDER as f64 {
                    self.errors.push(node_error(
                        arg,
                        format!(
                            "order {n} is above the supported {}: {msg}; cascade designs for more (`butterworth(10, wc) * butterworth(…)`)",
                            design::MAX_ORDER
                        ),
                    ));
                    None
                } else {
                    Some(n as usize)
                }
            }
            _ => {
                self.errors.push(node_error(arg, msg));
                None
            }
        }
    }

    fn design_ripple(&mut self, arg: &Node) -> Option<f64> {
        match &arg.kind {
            Kind::Num(q) if !q.is_zero() => Some(q.to_f64()),
            _ => {
                self.errors.push(node_error(
                    arg,
                    "the pass-band ripple rp_db of `chebyshev1(n, rp_db, wc)` must be a positive literal in dB, e.g. `1` or `0.5`",
                ));
                None
            }
        }
    }

    fn design_frequency(&mut self, d: Design, arg: &Node) -> Option<Ratio> {
        let r = self.eval(arg);
        if r.has_s() {
            let at = first_s(arg).unwrap_or(arg);
            self.errors.push(node_error(
                at,
                format!(
                    "`s` in a frequency of `{}`: frequencies are parameter expressions in rad/s",
                    d.signature()
                ),
            ));
            return None;
        }
        Some(r)
    }

    /// `butterworth(n, wc)`, `bessel(n, wc)`, `chebyshev1(n, rp_db, wc)`,
    /// `butterworth_bandpass(n, w1, w2)`: the prototype of `crate::design` under p = s/wc, or
    /// under the band-pass substitution p = (s² + w1·w2)/((w2 − w1)·s) (scipy `lp2bp`).
    fn design(&mut self, node: &Node, func: &Ident, args: &[Node]) -> Ratio {
        let Some(d) = design_function(func) else {
            return Self::one();
        };
        if self.in_denominator {
            self.errors.push(node_error(
                node,
                format!(
                    "a design in a denominator: `{}` is a filter F(s), and 1/F(s) is improper, not a filter; multiply designs and sections instead",
                    d.signature()
                ),
            ));
            return Self::one();
        }
        let arity = d.arity();
        if args.len() != arity {
            self.errors.push(node_error(
                node,
                format!(
                    "`{func}` takes {arity} arguments: `{}`, frequencies in rad/s",
                    d.signature()
                ),
            ));
            return Self::one();
        }
        let n = self.design_order(d, &args[0]);
        let rp = match d {
            Design::Chebyshev1 => self.design_ripple(&args[1]),
            _ => Some(0.0),
        };
        let freqs: Vec<Option<Ratio>> = args[arity - d.frequencies()..]
            .iter()
            .map(|a| self.design_frequency(d, a))
            .collect();
        let (Some(n), Some(rp)) = (n, rp) else {
            return Self::one();
        };
        let Some(freqs) = freqs.into_iter().collect::<Option<Vec<Ratio>>>() else {
            return Self::one();
        };
        let proto = match d {
            Design::Butterworth | Design::ButterworthBandpass => design::butterworth(n),
            Design::Bessel => design::bessel(n),
            Design::Chebyshev1 => design::chebyshev1(n, rp),
        };
        let gain = self.number(proto.gain);
        let coefs: Vec<Ratio> = proto.den.iter().map(|&c| self.number(c)).collect();
        let r = if d == Design::ButterworthBandpass {
            let w0sq = freqs[0].mul(&freqs[1]);
            let bw = freqs[1].sub(&freqs[0]);
            match (w0sq, bw) {
                (Ok(w0sq), Ok(bw)) => {
                    let bw = self.factor(bw);
                    bandpass(&gain, &coefs, &w0sq, &bw)
                }
                (Err(e), _) | (_, Err(e)) => Err(e),
            }
        } else {
            let wc = self.factor(freqs[0].clone());
            lowpass(&gain, &coefs, &wc)
        };
        self.overflow(node, r)
    }
}

/// gain·wc^n / Σ c_k wc^(n−k) s^k: the prototype under p = s/wc.
fn lowpass(gain: &Ratio, c: &[Ratio], wc: &Ratio) -> Result<Ratio, Overflow> {
    let n = c.len() - 1;
    let mut den = Ratio::constant(Coef::default());
    for (k, ck) in c.iter().enumerate() {
        let wk = wc.pow((n - k) as i64)?.ok_or(Overflow)?;
        let sk = Ratio::s().pow(k as i64)?.ok_or(Overflow)?;
        den = den.add(&ck.mul(&wk)?.mul(&sk)?)?;
    }
    let num = gain.mul(&wc.pow(n as i64)?.ok_or(Overflow)?)?;
    num.div(&den)?.ok_or(Overflow)
}

/// gain·(bw·s)^n / Σ c_k (s² + w0²)^k (bw·s)^(n−k): the prototype under
/// p = (s² + w0²)/(bw·s), multiplied through by (bw·s)^n.
fn bandpass(gain: &Ratio, c: &[Ratio], w0sq: &Ratio, bw: &Ratio) -> Result<Ratio, Overflow> {
    let n = c.len() - 1;
    let bws = bw.mul(&Ratio::s())?;
    let quad = Ratio::s().pow(2)?.ok_or(Overflow)?.add(w0sq)?;
    let mut den = Ratio::constant(Coef::default());
    for (k, ck) in c.iter().enumerate() {
        let term = ck
            .mul(&quad.pow(k as i64)?.ok_or(Overflow)?)?
            .mul(&bws.pow((n - k) as i64)?.ok_or(Overflow)?)?;
        den = den.add(&term)?;
    }
    let num = gain.mul(&bws.pow(n as i64)?.ok_or(Overflow)?)?;
    num.div(&den)?.ok_or(Overflow)
}

/// Is the declaration marked `#[biproper]`?
pub fn is_marked_biproper(decl: &Declaration) -> bool {
    decl.attrs.iter().any(|a| a.path().is_ident("biproper"))
}

/// Checks names, evaluates the body, and checks the resulting F(s).
pub fn analyse(decl: &Declaration) -> Result<Analysed, syn::Error> {
    let mut errors = Vec::new();
    for (i, p) in decl.params.iter().enumerate() {
        if p == "s" {
            errors.push(syn::Error::new(
                p.span(),
                "`s` is the Laplace variable and cannot be a parameter: choose another name",
            ));
        }
        if decl.params[..i].contains(p) {
            errors.push(syn::Error::new(
                p.span(),
                format!("duplicate parameter `{p}`: each parameter is declared once"),
            ));
        }
    }
    let mut ctx = Ctx {
        params: &decl.params,
        atoms: Vec::new(),
        errors: Vec::new(),
        in_denominator: false,
    };
    let f = ctx.eval(&decl.body);
    errors.append(&mut ctx.errors);
    if errors.is_empty() {
        let biproper_ok = is_marked_biproper(decl);
        let body = &decl.body;
        let dn = f.num.degree();
        let dd = f.den.degree().unwrap_or(0);
        match dn {
            None => errors.push(node_error(body, "F(s) is identically zero")),
            Some(_) if dd == 0 => errors.push(node_error(
                body,
                "the denominator of F(s) has no `s`: F would be a gain or a polynomial, not a filter; a filter needs poles, e.g. `k / (s + k)`",
            )),
            Some(n) if n > dd => errors.push(node_error(
                numerator_node(body),
                format!(
                    "F(s) is improper (numerator degree {n} > denominator degree {dd}): its impulse response would contain derivatives of δ(t); make the denominator degree larger than the numerator degree"
                ),
            )),
            Some(n) if n == dd && !biproper_ok => errors.push(node_error(
                numerator_node(body),
                format!(
                    "F(s) is biproper (numerator and denominator both of degree {n}): f(0⁺) would be infinite (a Dirac impulse at t = 0), so it cannot be an observer filter; lower the numerator degree, or mark the declaration `#[biproper]` to use it only as a section of a series"
                ),
            )),
            Some(n) if n < dd && biproper_ok => errors.push(node_error(
                body,
                "`#[biproper]` on a strictly proper F(s): remove the attribute (strictly proper filters get a ḟ counterpart)",
            )),
            _ => {}
        }
    }
    if let Some(first) = errors.into_iter().reduce(|mut a, b| {
        a.combine(b);
        a
    }) {
        return Err(first);
    }
    let order = f.den.degree().unwrap_or(0);
    let biproper = f.num.degree() == Some(order);
    let derivative_num =
        if biproper {
            None
        } else {
            Some(derivative_numerator(&f.num, &f.den).map_err(|_| {
                node_error(&decl.body, "the exact coefficient arithmetic overflowed")
            })?)
        };
    Ok(Analysed {
        order,
        num: f.num,
        den: f.den,
        biproper,
        derivative_num,
        atoms: ctx.atoms,
    })
}

/// The numerator operand when the body is a division, else the body itself.
fn numerator_node(body: &Node) -> &Node {
    match &body.kind {
        Kind::Bin(Op::Div, num, _) => num,
        _ => body,
    }
}
