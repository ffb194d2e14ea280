//! Builds the rational function of a declaration and checks it, reporting every mistake with a
//! span on the offending tokens and a message that says what to write instead.

use proc_macro2::{Span, TokenStream};
use quote::quote;
use syn::Ident;

use crate::ast::{Declaration, Kind, Node, Op};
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
                let b = self.eval(rhs);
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
                let b = self.eval(base);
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
            Kind::Call(func, args) => {
                let Some(name) = FUNCTIONS.iter().copied().find(|f| func == f) else {
                    self.errors.push(syn::Error::new(
                        func.span(),
                        format!(
                            "unknown function `{func}`: allowed are {}",
                            FUNCTIONS.join(", ")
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
