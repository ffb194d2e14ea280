//! Syntax of a declaration: `#[attrs] vis Name { p1, p2 } = <expression in s>;`
//!
//! Expressions: numbers, parameters, `s`, `+ - * /`, parentheses, `base ^ n` with an integer
//! literal `n` (binding tighter than `*`, `/` and unary minus, as in mathematics: `-s^2` is
//! `-(s^2)`), and calls `sqrt(..)`, `exp(..)`, `ln(..)`, `sin(..)`, `cos(..)`, `tan(..)` on
//! parameter-only expressions.

use proc_macro2::Span;
use syn::parse::{Parse, ParseStream};
use syn::{braced, parenthesized, Attribute, Ident, Lit, Token, Visibility};

use crate::rational::Q;

/// All declarations of one macro call.
pub struct Declarations(pub Vec<Declaration>);

/// One `vis Name { params } = body;`.
pub struct Declaration {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub params: Vec<Ident>,
    pub body: Node,
}

/// An expression node with the span of its first and last token.
pub struct Node {
    pub kind: Kind,
    pub start: Span,
    pub end: Span,
}

/// Binary operators.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Op {
    Add,
    Sub,
    Mul,
    Div,
}

pub enum Kind {
    Num(Q),
    Var(Ident),
    Neg(Box<Node>),
    Bin(Op, Box<Node>, Box<Node>),
    Pow(Box<Node>, i64, Span),
    Call(Ident, Vec<Node>),
}

impl Parse for Declarations {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut out = Vec::new();
        if input.is_empty() {
            return Err(
                input.error("expected a declaration such as `pub LowPass1 { k } = k / (s + k);`")
            );
        }
        while !input.is_empty() {
            out.push(input.parse()?);
        }
        Ok(Declarations(out))
    }
}

impl Parse for Declaration {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let vis: Visibility = input.parse()?;
        let name: Ident = input.parse()?;
        let content;
        braced!(content in input);
        let params = content.parse_terminated(Ident::parse, Token![,])?;
        let eq: Token![=] = input.parse()?;
        if input.peek(Token![;]) || input.is_empty() {
            return Err(syn::Error::new(
                eq.span,
                "empty transfer function: write F(s) after `=`, e.g. `= k / (s + k);`",
            ));
        }
        let body = parse_expr(input, 0)?;
        if !input.peek(Token![;]) {
            return Err(input.error("expected `;` or an operator (`+ - * / ^`)"));
        }
        input.parse::<Token![;]>()?;
        Ok(Declaration {
            attrs,
            vis,
            name,
            params: params.into_iter().collect(),
            body,
        })
    }
}

fn parse_expr(input: ParseStream, min_prec: u8) -> syn::Result<Node> {
    let mut lhs = parse_unary(input)?;
    loop {
        let (op, prec) = if input.peek(Token![+]) {
            (Op::Add, 1)
        } else if input.peek(Token![-]) {
            (Op::Sub, 1)
        } else if input.peek(Token![*]) {
            (Op::Mul, 2)
        } else if input.peek(Token![/]) {
            (Op::Div, 2)
        } else {
            break;
        };
        if prec < min_prec {
            break;
        }
        let _: proc_macro2::Punct = input.parse()?;
        let rhs = parse_expr(input, prec + 1)?;
        let (start, end) = (lhs.start, rhs.end);
        lhs = Node {
            kind: Kind::Bin(op, Box::new(lhs), Box::new(rhs)),
            start,
            end,
        };
    }
    Ok(lhs)
}

fn parse_unary(input: ParseStream) -> syn::Result<Node> {
    if input.peek(Token![-]) {
        let minus: Token![-] = input.parse()?;
        let operand = parse_unary(input)?;
        let end = operand.end;
        return Ok(Node {
            kind: Kind::Neg(Box::new(operand)),
            start: minus.span,
            end,
        });
    }
    if input.peek(Token![+]) {
        input.parse::<Token![+]>()?;
        return parse_unary(input);
    }
    parse_power(input)
}

fn parse_power(input: ParseStream) -> syn::Result<Node> {
    let base = parse_atom(input)?;
    if !input.peek(Token![^]) {
        return Ok(base);
    }
    input.parse::<Token![^]>()?;
    let (exponent, span) = parse_exponent(input)?;
    if input.peek(Token![^]) {
        return Err(input.error("chained powers are ambiguous: add parentheses, e.g. `(s^2)^3`"));
    }
    let start = base.start;
    Ok(Node {
        kind: Kind::Pow(Box::new(base), exponent, span),
        start,
        end: span,
    })
}

fn parse_exponent(input: ParseStream) -> syn::Result<(i64, Span)> {
    if input.peek(syn::token::Paren) {
        let content;
        parenthesized!(content in input);
        let r = parse_exponent(&content)?;
        if !content.is_empty() {
            return Err(
                content.error("the exponent must be an integer literal such as `2` or `-1`")
            );
        }
        return Ok(r);
    }
    let negative = if input.peek(Token![-]) {
        input.parse::<Token![-]>()?;
        true
    } else {
        false
    };
    match input.parse::<Lit>() {
        Ok(Lit::Int(i)) => {
            let v: i64 = i.base10_parse()?;
            Ok((if negative { -v } else { v }, i.span()))
        }
        Ok(Lit::Float(f)) => Err(syn::Error::new(
            f.span(),
            format!(
                "non-integer power `{}`: F(s) must be rational in s, so exponents are integers",
                f.base10_digits()
            ),
        )),
        Ok(other) => Err(syn::Error::new(
            other.span(),
            "the exponent must be an integer literal such as `2`",
        )),
        Err(_) => Err(input.error(
            "the exponent must be an integer literal such as `2` (parameters are not allowed as exponents)",
        )),
    }
}

fn parse_atom(input: ParseStream) -> syn::Result<Node> {
    if input.peek(syn::token::Paren) {
        let content;
        let paren = parenthesized!(content in input);
        if content.is_empty() {
            return Err(syn::Error::new(paren.span.join(), "empty parentheses"));
        }
        let inner = parse_expr(&content, 0)?;
        if !content.is_empty() {
            return Err(content.error("expected an operator (`+ - * / ^`) or `)`"));
        }
        return Ok(Node {
            start: paren.span.open(),
            end: paren.span.close(),
            kind: inner.kind,
        });
    }
    if input.peek(Lit) {
        let lit: Lit = input.parse()?;
        let span = lit.span();
        let digits = match &lit {
            Lit::Int(i) => {
                check_suffix(i.suffix(), span)?;
                i.base10_digits().to_string()
            }
            Lit::Float(f) => {
                check_suffix(f.suffix(), span)?;
                f.base10_digits().to_string()
            }
            _ => return Err(syn::Error::new(span, "expected a number")),
        };
        let q = Q::from_decimal(&digits).ok_or_else(|| {
            syn::Error::new(span, "this number is too large or too precise to be exact")
        })?;
        return Ok(Node {
            kind: Kind::Num(q),
            start: span,
            end: span,
        });
    }
    if input.peek(Ident) {
        let ident: Ident = input.parse()?;
        let start = ident.span();
        if input.peek(syn::token::Paren) {
            let content;
            let paren = parenthesized!(content in input);
            let mut args = Vec::new();
            while !content.is_empty() {
                args.push(parse_expr(&content, 0)?);
                if content.is_empty() {
                    break;
                }
                content.parse::<Token![,]>()?;
            }
            return Ok(Node {
                kind: Kind::Call(ident, args),
                start,
                end: paren.span.close(),
            });
        }
        return Ok(Node {
            kind: Kind::Var(ident),
            start,
            end: start,
        });
    }
    Err(input.error("expected a number, a parameter, `s`, a function call or `( … )`"))
}

fn check_suffix(suffix: &str, span: Span) -> syn::Result<()> {
    match suffix {
        "" | "f64" | "f32" => Ok(()),
        other => Err(syn::Error::new(
            span,
            format!("numeric suffix `{other}` is not allowed: the scalar type is generic"),
        )),
    }
}
